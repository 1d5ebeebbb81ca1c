/*
 * The FMI 2.0 logger callback (fmi2CallbackLogger) of the cosim master.
 *
 * fmi2CallbackLogger is variadic: the message is a printf format with arguments. This
 * function formats it with vsnprintf into a fixed buffer (longer messages are cut, never
 * overflow) and hands the result to the Rust side, cosim_fmi2_log_forward, which checks
 * every other argument and forwards the message to the `log` crate.
 */
#define __USE_MINGW_ANSI_STDIO 1 /* C99 vsnprintf on mingw-w64 (return value, termination) */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

/* Longest formatted message in bytes, terminating NUL included. */
#define COSIM_LOG_BUFFER_BYTES 4096

/* Defined in src/import/logger.rs. */
void cosim_fmi2_log_forward(void *environment, const char *instance_name, int status,
                            const char *category, const char *message, size_t length,
                            int truncated);

size_t cosim_fmi2_log_buffer_bytes(void) { return COSIM_LOG_BUFFER_BYTES; }

/* status is the C enum fmi2Status, an unsigned int; the Rust side reads it as int. */
void cosim_fmi2_logger(void *environment, const char *instance_name, unsigned int status,
                       const char *category, const char *format, ...) {
    char buffer[COSIM_LOG_BUFFER_BYTES];
    size_t length = 0;
    int truncated = 0;
    buffer[0] = '\0';
    if (format != NULL) {
        va_list args;
        va_start(args, format);
        int n = vsnprintf(buffer, sizeof buffer, format, args);
        va_end(args);
        buffer[sizeof buffer - 1] = '\0';
        if (n < 0) {
            /* An encoding error, or a pre-C99 vsnprintf that cut the message. */
            length = strlen(buffer);
            truncated = 1;
        } else if ((size_t)n >= sizeof buffer) {
            length = sizeof buffer - 1;
            truncated = 1;
        } else {
            length = (size_t)n;
        }
    }
    cosim_fmi2_log_forward(environment, instance_name, (int)status, category,
                           format != NULL ? buffer : NULL, length, truncated);
}
