/* The fmi2CallbackLogger given to every FMU instance.
 *
 * The FMI 2.0 logger is a C variadic function (printf-style message plus arguments),
 * which stable Rust cannot define. This shim formats the message with vsnprintf (sizing
 * it first, so long messages are not truncated) and hands the finished text to the
 * instance's message sink: componentEnvironment points to a struct whose first member
 * is a Rust `extern "C"` function receiving the formatted message. */

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*mfde_log_sink_fn)(void *sink, const char *instance_name, int status,
                                 const char *category, const char *message);

/* Layout shared with `LogSink` in src/fmi/instance.rs (#[repr(C)], callback first). */
typedef struct {
    mfde_log_sink_fn callback;
} mfde_log_sink;

void mfde_fmi2_logger(void *component_environment, const char *instance_name, int status,
                      const char *category, const char *message, ...) {
    mfde_log_sink *sink = (mfde_log_sink *)component_environment;
    if (sink == NULL || sink->callback == NULL) {
        return;
    }
    if (message == NULL) {
        sink->callback(sink, instance_name, status, category, "");
        return;
    }
    va_list args;
    va_start(args, message);
    va_list sizing;
    va_copy(sizing, args);
    int length = vsnprintf(NULL, 0, message, sizing);
    va_end(sizing);
    if (length < 0) {
        va_end(args);
        /* An unformattable message is still worth seeing raw. */
        sink->callback(sink, instance_name, status, category, message);
        return;
    }
    char *formatted = (char *)malloc((size_t)length + 1);
    if (formatted == NULL) {
        va_end(args);
        sink->callback(sink, instance_name, status, category, message);
        return;
    }
    vsnprintf(formatted, (size_t)length + 1, message, args);
    va_end(args);
    sink->callback(sink, instance_name, status, category, formatted);
    free(formatted);
}
