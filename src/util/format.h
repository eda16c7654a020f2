/* Numbers as text, in one place: the shortest decimal that reads back as the same double.
 * Used by messages (config, envelope, optimizer) and by every output format of the CLI. */
#ifndef EQTUNE_UTIL_FORMAT_H
#define EQTUNE_UTIL_FORMAT_H

#include <stddef.h>

/* Shortest round-trip text of a finite x ("0.1", "2.5e+09", "-3"), "nan"/"inf" otherwise; -0
 * is written "0". For data output: %g style of 15 to 17 significant digits. */
void eqt_format_number(char *buf, size_t size, double x);

/* For messages: the shortest text that reads back as x with every integer digit of moderate
 * numbers kept ("300", not "3e+02"; "0.1", not "0.10000000000000001"). */
void eqt_format_real(char *buf, size_t size, double x);

/* `s` for a message, control characters escaped as in C ("\n", "\t", "\x1b"), cut to fit
 * `size` (a user's string echoed in a message must not move the cursor or clear the screen). */
void eqt_escape_text(char *buf, size_t size, const char *s);

#endif
