/* The FMI 2.0 logger is C-variadic (printf-style), which stable Rust can call but not
 * define. This shim formats the message with vsnprintf, exactly as a C master would,
 * and hands the finished text to a non-variadic sink written in Rust by the test.
 * componentEnvironment must point to a struct whose first member is that sink. */
#include <stdarg.h>
#include <stdio.h>

typedef void (*vehicle5dof_test_sink)(void *environment, const char *instance_name,
                                      int status, const char *category,
                                      const char *message);

void vehicle5dof_test_logger(void *environment, const char *instance_name, int status,
                             const char *category, const char *format, ...) {
    char message[8192];
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(message, sizeof message, format, arguments);
    va_end(arguments);
    if (environment != NULL) {
        vehicle5dof_test_sink sink = *(vehicle5dof_test_sink *)environment;
        sink(environment, instance_name, status, category, message);
    }
}
