"""The app layer: services that turn a pack and a request into results plus diagnostics.

:mod:`.render` (one frame), :mod:`.check` (the CI gate), :mod:`.bench` (profiles against each other),
:mod:`.watch` (rebuild on edit), :mod:`.imagediff` (the one golden-image metric), :mod:`.options`
(values the command line and the services parse alike). Services never end the process: the command
line (:mod:`enigma_pack.cli`) maps their results to output and exit codes.
"""
