/* The CSV's float text (see float_text.py): rows of doubles written as
 * Python's repr writes them, and such rows read back.
 *
 * Writing: std::to_chars gives the shortest digits that read back to the
 * same double (the digits of Python's repr, David Gay's dtoa mode 0: the
 * shortest string that rounds to it, the nearest such), then they are laid
 * out by repr's rules: fixed notation for a decimal exponent -5 < e < 16
 * (an integer ends in ".0"), else d.ddde-05 / de+16 (a sign and at least
 * two digits); inf, -inf, nan; -0.0. Reading: std::from_chars (correctly
 * rounded) of plain fields only; anything else (another width, a blank
 * line, a space, '\r', a '+' or a word but inf and nan) is refused, for the
 * caller to read the text its usual way. */
#include <charconv>
#include <cmath>
#include <cstring>

namespace {

char *put_digits(char *p, const char *digits, int n) {
    std::memcpy(p, digits, (size_t)n);
    return p + n;
}

char *put_zeros(char *p, int n) {
    for (int i = 0; i < n; i++) *p++ = '0';
    return p;
}

/* x as Python's repr(x) at p; returns the end. At most 24 characters. */
char *put_repr(char *p, double x) {
    if (std::isnan(x)) return put_digits(p, "nan", 3);
    if (std::isinf(x)) return x < 0 ? put_digits(p, "-inf", 4) : put_digits(p, "inf", 3);
    char text[40];
    const char *s = text, *end = std::to_chars(text, text + sizeof text, x,
                                               std::chars_format::scientific).ptr;
    if (*s == '-') { *p++ = '-'; s++; }
    char digits[24];
    int n = 0;
    digits[n++] = *s++;
    if (*s == '.')
        for (s++; *s != 'e'; s++) digits[n++] = *s;
    s++;  /* 'e' */
    int negative = *s++ == '-', e = 0;
    while (s < end) e = 10 * e + (*s++ - '0');
    if (negative) e = -e;
    int point = e + 1;  /* digits before the decimal point */
    if (point <= -4 || point > 16) {
        *p++ = digits[0];
        if (n > 1) { *p++ = '.'; p = put_digits(p, digits + 1, n - 1); }
        *p++ = 'e';
        *p++ = e < 0 ? '-' : '+';
        int a = e < 0 ? -e : e;
        if (a >= 100) { *p++ = (char)('0' + a / 100); a %= 100; }
        *p++ = (char)('0' + a / 10);
        *p++ = (char)('0' + a % 10);
    } else if (point <= 0) {
        *p++ = '0'; *p++ = '.';
        p = put_zeros(p, -point);
        p = put_digits(p, digits, n);
    } else if (point < n) {
        p = put_digits(p, digits, point);
        *p++ = '.';
        p = put_digits(p, digits + point, n - point);
    } else {
        p = put_digits(p, digits, n);
        p = put_zeros(p, point - n);
        *p++ = '.'; *p++ = '0';
    }
    return p;
}

int word(const char *s, const char *end, const char *w) {
    size_t n = std::strlen(w);
    return (size_t)(end - s) >= n && std::memcmp(s, w, n) == 0;
}

/* One field at s (up to end): its value in *x, the end of it; NULL if it is
 * not a plain number, inf, -inf or nan. */
const char *field(const char *s, const char *end, double *x) {
    const char *stop = s;
    while (stop < end && *stop != ',' && *stop != '\n') stop++;
    if (word(s, stop, "nan") && stop - s == 3) { *x = NAN; return stop; }
    if (word(s, stop, "inf") && stop - s == 3) { *x = INFINITY; return stop; }
    if (word(s, stop, "-inf") && stop - s == 4) { *x = -INFINITY; return stop; }
    for (const char *c = s; c < stop; c++)
        if (!((*c >= '0' && *c <= '9') || *c == '.' || *c == 'e' || *c == 'E' || *c == '-' ||
              *c == '+'))
            return nullptr;
    if (s == stop || *s == '+') return nullptr;
    auto r = std::from_chars(s, stop, *x);
    return r.ec == std::errc() && r.ptr == stop ? stop : nullptr;
}

}  // namespace

extern "C" {

/* rows x cols doubles (row-major) as CSV lines at out (room for
 * rows * cols * 25 bytes); returns the bytes written. */
long mgsta_format_rows(const double *data, long rows, long cols, char *out) {
    char *p = out;
    for (long r = 0; r < rows; r++) {
        for (long c = 0; c < cols; c++) {
            if (c) *p++ = ',';
            p = put_repr(p, data[r * cols + c]);
        }
        *p++ = '\n';
    }
    return (long)(p - out);
}

/* The CSV lines of text[0 .. len) into out (room for max_rows x cols);
 * lines beginning with '#' are skipped. Returns the rows read, or -1 if
 * the text is not plain rows of `cols` fields each. */
long mgsta_parse_rows(const char *text, long len, long cols, double *out, long max_rows) {
    const char *s = text, *end = text + len;
    long rows = 0;
    while (s < end) {
        if (*s == '#') {
            while (s < end && *s != '\n') s++;
            s++;
            continue;
        }
        if (rows == max_rows) return -1;
        for (long c = 0; c < cols; c++) {
            s = field(s, end, out + rows * cols + c);
            if (!s) return -1;
            if (c + 1 < cols) {
                if (s == end || *s != ',') return -1;
                s++;
            } else if (s < end && *s != '\n') {
                return -1;
            }
        }
        s++;  /* the '\n' (or past the end) */
        rows++;
    }
    return rows;
}

}
