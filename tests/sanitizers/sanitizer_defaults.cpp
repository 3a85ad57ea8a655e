// Linked into the executables of KETTLE_SANITIZE builds only. PoCL, and the LLVM it compiles
// kernels with, keep kernel-build allocations until exit by design: LeakSanitizer is told so here
// (an environment variable would have to reach every test and every kettle the tests start).
extern "C" const char* __lsan_default_suppressions() { return "leak:libpocl.so\nleak:libLLVM-15.so\n"; }
extern "C" const char* __ubsan_default_options() { return "halt_on_error=1:print_stacktrace=1"; }
