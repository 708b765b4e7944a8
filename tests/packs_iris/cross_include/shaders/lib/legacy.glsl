const float unused_legacy = 0.0;
#else
const float tint = 1.0;
#endif
