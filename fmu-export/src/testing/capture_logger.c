/* A test-only FMI 2.0 logger. The callback is variadic, which stable Rust cannot define, so
 * this C shim formats the message as printf would (turning the FMU's "%%" back into "%")
 * and hands it to the Rust test harness. Linked only into test binaries. */
#include <stdarg.h>
#include <stdio.h>

extern void fmu_test_log_sink(void *env, const char *instance_name, int status,
                              const char *category, const char *message);

void fmu_test_capture_logger(void *env, const char *instance_name, int status,
                             const char *category, const char *message, ...) {
    char text[8192];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    fmu_test_log_sink(env, instance_name, status, category, text);
}
