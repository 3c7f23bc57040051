// A shared object that is not a law library.
extern "C" __attribute__((visibility("default"))) int something_else() { return 1; }
