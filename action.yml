# enigma-pack as a GitHub Action: lint a shader pack (SARIF to code scanning), render its scene set
# and compare with the committed goldens (`enigma-pack check`), annotate the pull request with
# file= and line=, and keep the report as an artifact.
#
#   - uses: actions/checkout@v4
#   - uses: <this repository>@<ref>
#     with: {pack: ., profiles: "LOW HIGH"}
#
# A large scene x profile grid spreads over a matrix with `shard: ${{ matrix.shard }}/4` and a
# final job that downloads every `enigma-check-*` artifact and runs
# `enigma-pack check PACK --merge DIR --merge DIR …` (see the README).
name: enigma-pack check
description: Lint, build, render and golden-check a Minecraft shader pack (Iris/OptiFine or Enigma ShaderBundle).
branding: {icon: image, color: purple}
inputs:
  pack:
    description: The pack folder (or .zip), relative to the workspace.
    default: "."
  scenes:
    description: Scenes to check, space-separated (built-in names or YAML files); empty = enigma-check.yaml's.
    default: ""
  profiles:
    description: Profiles to check, space-separated; empty = enigma-check.yaml's (else the default selection).
    default: ""
  flip:
    description: Also fail a case whose mean FLIP error against its golden exceeds this (0..1); empty = no FLIP gate.
    default: ""
  shard:
    description: "K/N: check only this slice of the profile x scene grid (a matrix job); empty = all of it."
    default: ""
  report:
    description: Report folder (results.json, index.html, images), uploaded as an artifact.
    default: check-report
  sarif:
    description: "Lint to SARIF and upload it to GitHub code scanning (the job needs security-events: write)."
    default: "true"
  python-version:
    description: Python to run enigma-pack with.
    default: "3.11"
outputs:
  report:
    description: The report folder.
    value: ${{ inputs.report }}
runs:
  using: composite
  steps:
    - uses: actions/setup-python@v5
      with: {python-version: "${{ inputs.python-version }}"}
    - name: Mesa's EGL and software GL driver
      shell: bash
      run: |
        if command -v sudo >/dev/null; then SUDO=sudo; else SUDO=; fi
        $SUDO apt-get update -qq && $SUDO apt-get install -y -qq libegl1 libgl1-mesa-dri >/dev/null
    - name: Install enigma-pack (from this action's checkout)
      shell: bash
      run: python -m pip install --quiet "${{ github.action_path }}"
    - name: Lint to SARIF
      if: inputs.sarif == 'true' && (inputs.shard == '' || startsWith(inputs.shard, '1/'))
      shell: bash
      run: enigma-pack lint "${{ inputs.pack }}" --all-profiles --format sarif > enigma-lint.sarif || true
    - name: Upload SARIF
      if: always() && inputs.sarif == 'true' && (inputs.shard == '' || startsWith(inputs.shard, '1/'))
      uses: github/codeql-action/upload-sarif@v3
      with: {sarif_file: enigma-lint.sarif, category: enigma-pack}
    - name: Check
      shell: bash
      env:
        PACK: ${{ inputs.pack }}
        SCENES: ${{ inputs.scenes }}
        PROFILES: ${{ inputs.profiles }}
        FLIP: ${{ inputs.flip }}
        SHARD: ${{ inputs.shard }}
        REPORT: ${{ inputs.report }}
      run: |
        args=(check "$PACK" --format github --report "$REPORT")
        for s in $SCENES; do args+=(--scene "$s"); done
        for p in $PROFILES; do args+=(--profile "$p"); done
        if [ -n "$FLIP" ]; then args+=(--flip "$FLIP"); fi
        if [ -n "$SHARD" ]; then args+=(--shard "$SHARD"); fi
        enigma-pack "${args[@]}"
    - name: Name the report artifact
      id: artifact
      if: always()
      shell: bash
      env: {SHARD: "${{ inputs.shard }}"}
      run: echo "name=enigma-check${SHARD:+-${SHARD//\//-of-}}" >> "$GITHUB_OUTPUT"
    - name: Keep the report
      if: always()
      uses: actions/upload-artifact@v4
      with:
        name: ${{ steps.artifact.outputs.name }}
        path: ${{ inputs.report }}
