const float gain = 2.0;
#else
const float scale = 0.5;
#endif
