// Default options of the sanitizer runtimes, linked into every binary of a GRAN_SANITIZE or
// GRAN_FUZZ build (the runtime calls these hooks at start; ASAN_OPTIONS / UBSAN_OPTIONS in the
// environment still override them). A finding exits with code 86: the shell tests expect exit 1
// for bad input, so the runtimes' default exit code 1 would let a memory error pass as a clean
// refusal.
extern "C" {
const char* __asan_default_options() { return "exitcode=86:detect_leaks=1:strict_string_checks=1"; }
const char* __ubsan_default_options() { return "exitcode=86:halt_on_error=1:print_stacktrace=1"; }
const char* __lsan_default_options() { return "exitcode=86"; }
}
