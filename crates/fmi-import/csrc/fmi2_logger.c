/* The FMI 2 logger callback of fmi-import.
 *
 * Why C: fmi2CallbackLogger is a C-variadic function type
 *   void (*)(fmi2ComponentEnvironment, fmi2String instanceName, fmi2Status status,
 *            fmi2String category, fmi2String message, ...)
 * and the FMU calls it with printf-style arguments. Stable Rust can call variadic
 * functions but cannot define one, and a non-variadic Rust function cast to the variadic
 * type relies on one platform's calling convention and cannot read the arguments. This
 * function has exactly the type the FMU's ABI demands; it formats the message with
 * vsnprintf and hands the finished text to Rust (fmi_import_fmi2_log_message, a plain
 * extern "C" function in src/logger.rs).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

void fmi_import_fmi2_log_message(void *env, const char *instance_name, int status,
                                 const char *category, const char *message);

void fmi_import_fmi2_logger(void *env, const char *instance_name, int status,
                            const char *category, const char *message, ...) {
    char stack[512];
    char *heap = NULL;
    const char *text = message;
    va_list args;
    int n;

    if (message != NULL) {
        va_start(args, message);
        n = vsnprintf(NULL, 0, message, args);
        va_end(args);
        if (n >= 0 && (size_t)n < sizeof stack) {
            va_start(args, message);
            vsnprintf(stack, sizeof stack, message, args);
            va_end(args);
            text = stack;
        } else if (n >= 0) {
            heap = (char *)malloc((size_t)n + 1);
            va_start(args, message);
            if (heap != NULL) {
                vsnprintf(heap, (size_t)n + 1, message, args);
                text = heap;
            } else {
                /* Out of memory: the message truncated to the stack buffer. */
                vsnprintf(stack, sizeof stack, message, args);
                text = stack;
            }
            va_end(args);
        }
        /* n < 0 (an encoding error): the format string itself is passed on. */
    }
    fmi_import_fmi2_log_message(env, instance_name, status, category, text);
    free(heap);
}
