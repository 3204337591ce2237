/* The text of a trace's data rows, as orchestration/runs/trace_io.py's format_trace writes them, byte for byte:
 * the time column as given (Python's repr, formatted by the caller), then each value as printf's "%.10g".
 *
 * Why in C: the rows of a 10 s run are 1.9 million values; Python's formatting and glibc's snprintf both take
 * about 0.5 s for them, most of a `reflexwalk run` after its walk. format_g10 below gives the same characters as
 * "%.10g" for every value in [1e-4, 1e10) (where walking signals live) from one exact scaling and one rounding in
 * double arithmetic, and hands everything else, and every value within 1e-5 of a rounding tie, to snprintf.
 * tests/orchestration/test_trace_text.py compares it with Python's own formatting on millions of values,
 * ties and powers of ten included.
 *
 * Plain C99, libc and libm only; no Python API (loaded with ctypes by trace_text.py).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#define G10_MAX 24 /* longest "%.10g" text: "-1.234567891e-308" is 17 characters */

/* 10^k, exact in double for 0 <= k <= 22 */
static const double POW10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13};

static int format_slow(double x, char *out) { return snprintf(out, G10_MAX, "%.10g", x); }

/* "%.10g" of x into out (no terminating NUL needed by the caller); returns the length. */
static int format_g10(double x, char *out) {
    double a = fabs(x);
    if (x == 0.0) { /* a sixth of a walk's values (swing-phase forces, switches) */
        int k = 0;
        if (signbit(x)) {
            out[k++] = '-';
        }
        out[k++] = '0';
        return k;
    }
    if (!(a >= 1e-4 && a < 1e10)) {
        return format_slow(x, out); /* exponent form, and NaN/inf (trace_io refuses those before) */
    }
    /* decimal exponent e of a: 10^e <= a < 10^(e+1), from the powers as doubles; a wrong guess at a power's
     * edge shows as a scaled value outside [1e9, 1e10) and goes to snprintf */
    int e = 9;
    while (e > -4 && a < (e >= 0 ? POW10[e] : 1.0 / POW10[-e])) {
        e--;
    }
    /* m = a * 10^(9 - e) in [1e9, 1e10): 10^(9-e) is exact (9 - e <= 13), so m has one rounding, an error of at
     * most half an ulp of 1e10, about 1e-6 */
    double m = a * POW10[9 - e];
    if (m < 1e9 || m >= 9999999999.49) {
        return format_slow(x, out);
    }
    double whole = floor(m);
    double frac = m - whole;
    if (fabs(frac - 0.5) < 1e-5) {
        return format_slow(x, out); /* too close to a tie for one rounding to decide it */
    }
    long long n = (long long)whole + (frac > 0.5 ? 1 : 0); /* the 10 significant digits, < 10^10 */
    char digits[10];
    for (int i = 9; i >= 0; i--) {
        digits[i] = (char)('0' + (int)(n % 10));
        n /= 10;
    }
    int last = 9; /* %g drops trailing zeros of the fraction */
    while (last > 0 && digits[last] == '0') {
        last--;
    }
    int k = 0;
    if (x < 0) {
        out[k++] = '-';
    }
    if (e >= 0) { /* d0..de . d(e+1)..dlast */
        memcpy(out + k, digits, (size_t)(e + 1));
        k += e + 1;
        if (last > e) {
            out[k++] = '.';
            memcpy(out + k, digits + e + 1, (size_t)(last - e));
            k += last - e;
        }
    } else { /* 0 . (-e-1 zeros) d0..dlast */
        out[k++] = '0';
        out[k++] = '.';
        for (int i = 0; i < -e - 1; i++) {
            out[k++] = '0';
        }
        memcpy(out + k, digits, (size_t)(last + 1));
        k += last + 1;
    }
    return k;
}

/* The capacity rw_trace_rows needs at most: the time texts plus, per row, a newline and 24 bytes per value. */
long rw_trace_rows_capacity(long time_text_bytes, long rows, int columns) {
    return time_text_bytes + rows * (1 + (long)columns * (1 + G10_MAX));
}

/* Writes `rows` lines "time,v1,...,vn\n" into out. time_text holds the rows' time texts one after another,
 * time_end[r] is where row r's text ends; values is row-major, rows x columns. Returns the bytes written, or -1
 * when capacity (see rw_trace_rows_capacity) is too small. */
long rw_trace_rows(const char *time_text, const long *time_end, const double *values, long rows, int columns,
                   char *out, long capacity) {
    if (capacity < rw_trace_rows_capacity(rows > 0 ? time_end[rows - 1] : 0, rows, columns)) {
        return -1;
    }
    long k = 0;
    long start = 0;
    for (long r = 0; r < rows; r++) {
        long length = time_end[r] - start;
        memcpy(out + k, time_text + start, (size_t)length);
        k += length;
        start = time_end[r];
        const double *row = values + r * (long)columns;
        for (int c = 0; c < columns; c++) {
            out[k++] = ',';
            k += format_g10(row[c], out + k);
        }
        out[k++] = '\n';
    }
    return k;
}

/* One value, for the tests: "%.10g" of x into out (at least 24 bytes); returns the length. */
int rw_format_g10(double x, char *out) { return format_g10(x, out); }
