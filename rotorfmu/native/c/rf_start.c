/* rf_start.c: see rf_start.h. A strict reader of the one JSON shape the start-values file has. */
#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rf_core.h"
#include "rf_start.h"

#define RF_START_MAX_BYTES (1u << 20)
#define RF_NAME_MAX 256

typedef struct {
    rf_instance *inst;
    const char *path;
    const char *text;
    size_t size, at;
    char name[RF_NAME_MAX]; /* the entry being read, "" before the first */
    unsigned char *seen;    /* a variable named already */
} rf_reader;

static void fail(rf_reader *r, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void fail(rf_reader *r, const char *format, ...) {
    char what[256];
    va_list args;
    if (r->inst->start_error[0]) return; /* the first fault is the one to name */
    va_start(args, format);
    vsnprintf(what, sizeof what, format, args);
    va_end(args);
    if (r->name[0])
        snprintf(r->inst->start_error, sizeof r->inst->start_error, "%s: entry \"%s\": %s", r->path, r->name, what);
    else
        snprintf(r->inst->start_error, sizeof r->inst->start_error, "%s: %s", r->path, what);
}

static int failed(const rf_reader *r) { return r->inst->start_error[0] != '\0'; }

static void skip_space(rf_reader *r) {
    while (r->at < r->size && strchr(" \t\r\n", r->text[r->at]) && r->text[r->at]) r->at++;
}

static int next_is(rf_reader *r, char c) {
    skip_space(r);
    if (r->at < r->size && r->text[r->at] == c) {
        r->at++;
        return 1;
    }
    return 0;
}

static const char *seen_as(const rf_reader *r) {
    return r->at < r->size ? "" : " (the file ends)";
}

/* A JSON string into r->name: plain characters and the escapes of the names a table has */
static int read_name(rf_reader *r) {
    size_t n = 0;
    skip_space(r);
    if (r->at >= r->size || r->text[r->at] != '"') {
        fail(r, "byte %zu: expected a variable name in double quotes%s", r->at + 1, seen_as(r));
        return 0;
    }
    r->at++;
    while (r->at < r->size && r->text[r->at] != '"') {
        char c = r->text[r->at++];
        if ((unsigned char)c < 0x20) {
            fail(r, "byte %zu: control character in a variable name", r->at);
            return 0;
        }
        if (c == '\\') {
            const char *from = "\"\\/bfnrt", *to = "\"\\/\b\f\n\r\t", *hit;
            if (r->at >= r->size || !(hit = strchr(from, r->text[r->at])) || !*hit) {
                fail(r, "byte %zu: unsupported escape in a variable name", r->at);
                return 0;
            }
            c = to[hit - from];
            r->at++;
        }
        if (n + 1 >= sizeof r->name) {
            fail(r, "byte %zu: a variable name longer than %d bytes", r->at, RF_NAME_MAX - 1);
            return 0;
        }
        r->name[n++] = c;
    }
    if (r->at >= r->size) {
        fail(r, "unterminated variable name (the file ends)");
        return 0;
    }
    r->at++;
    r->name[n] = '\0';
    return 1;
}

/* strtod in the C locale's notation whatever locale the host has set */
static double to_double(const char *number, size_t length) {
    char buffer[64];
    const char *point = localeconv()->decimal_point;
    size_t i;
    memcpy(buffer, number, length);
    buffer[length] = '\0';
    if (point && point[0] && strcmp(point, ".") != 0 && point[1] == '\0')
        for (i = 0; i < length; i++)
            if (buffer[i] == '.') buffer[i] = point[0];
    return strtod(buffer, NULL);
}

/* A value: true, false, a JSON number or Python's Infinity, -Infinity, NaN. *kind: 'b' boolean, 'i' an
   integer literal, 'r' any other number. */
static int read_value(rf_reader *r, double *value, char *kind) {
    static const struct { const char *word; double value; char kind; } words[] = {
        {"true", 1.0, 'b'}, {"false", 0.0, 'b'}, {"Infinity", HUGE_VAL, 'r'}, {"-Infinity", -HUGE_VAL, 'r'},
        {"NaN", NAN, 'r'}};
    size_t i, start, digits;
    skip_space(r);
    start = r->at;
    for (i = 0; i < sizeof words / sizeof words[0]; i++) {
        size_t n = strlen(words[i].word);
        if (r->size - r->at >= n && memcmp(r->text + r->at, words[i].word, n) == 0) {
            r->at += n;
            *value = words[i].value;
            *kind = words[i].kind;
            return 1;
        }
    }
    *kind = 'i';
    if (r->at < r->size && r->text[r->at] == '-') r->at++;
    for (digits = 0; r->at < r->size && r->text[r->at] >= '0' && r->text[r->at] <= '9'; digits++) r->at++;
    if (digits == 0 || (digits > 1 && r->text[r->at - digits] == '0')) goto bad;
    if (r->at < r->size && r->text[r->at] == '.') {
        *kind = 'r';
        r->at++;
        for (digits = 0; r->at < r->size && r->text[r->at] >= '0' && r->text[r->at] <= '9'; digits++) r->at++;
        if (digits == 0) goto bad;
    }
    if (r->at < r->size && (r->text[r->at] == 'e' || r->text[r->at] == 'E')) {
        *kind = 'r';
        r->at++;
        if (r->at < r->size && (r->text[r->at] == '+' || r->text[r->at] == '-')) r->at++;
        for (digits = 0; r->at < r->size && r->text[r->at] >= '0' && r->text[r->at] <= '9'; digits++) r->at++;
        if (digits == 0) goto bad;
    }
    if (r->at - start >= 63) goto bad;
    *value = to_double(r->text + start, r->at - start);
    return 1;
bad:
    if (start < r->size && r->text[start] == '"')
        fail(r, "byte %zu: a string, not a number, true or false", start + 1);
    else
        fail(r, "byte %zu: not a number, true or false%s", start + 1, seen_as(r));
    return 0;
}

static int find_variable(const char *name) {
    int i;
    for (i = 0; i < rf_M->n_variables; i++)
        if (rf_M->variables[i].length >= 1 && strcmp(rf_M->variables[i].name, name) == 0) return i;
    return -1;
}

/* Check one entry against the table and keep its value */
static void apply(rf_reader *r, double value, char kind) {
    int vr = find_variable(r->name);
    const rf_variable *var;
    if (vr < 0) {
        fail(r, "no such variable in %s", rf_M->identifier);
        return;
    }
    var = &rf_M->variables[vr];
    if (var->causality != RF_PARAMETER && var->causality != RF_INPUT) {
        fail(r, "not a parameter or input of %s, so it has no start value to set", rf_M->identifier);
        return;
    }
    if (var->length != 1) {
        fail(r, "an array; the file holds scalars");
        return;
    }
    if (r->seen[vr]) {
        fail(r, "named twice");
        return;
    }
    r->seen[vr] = 1;
    if (var->type == RF_BOOLEAN && kind != 'b') {
        fail(r, "a Boolean, so true or false");
        return;
    }
    if (var->type != RF_BOOLEAN && kind == 'b') {
        fail(r, "%s, so a number, not true or false", var->type == RF_INTEGER ? "an Integer" : "a Real");
        return;
    }
    if (var->type == RF_INTEGER && (kind != 'i' || !(value >= -2147483648.0 && value <= 2147483647.0))) {
        fail(r, "an Integer, so a whole number from -2147483648 to 2147483647 written without '.' or exponent");
        return;
    }
    r->inst->starts[vr] = value;
}

static void parse(rf_reader *r) {
    if (!next_is(r, '{')) {
        fail(r, "byte %zu: expected '{' (the file is one JSON object)%s", r->at + 1, seen_as(r));
        return;
    }
    if (!next_is(r, '}')) {
        do {
            double value;
            char kind;
            if (!read_name(r)) return;
            if (!next_is(r, ':')) {
                fail(r, "byte %zu: expected ':'%s", r->at + 1, seen_as(r));
                return;
            }
            if (!read_value(r, &value, &kind)) return;
            apply(r, value, kind);
            if (failed(r)) return;
        } while (next_is(r, ','));
        if (!next_is(r, '}')) {
            fail(r, "byte %zu: expected ',' or '}'%s", r->at + 1, seen_as(r));
            return;
        }
    }
    r->name[0] = '\0';
    skip_space(r);
    if (r->at < r->size) fail(r, "byte %zu: text after the object", r->at + 1);
}

/* "http:...": a scheme of two or more characters (one is a Windows drive) */
static int has_scheme(const char *p) {
    size_t n = 0;
    while ((p[n] >= 'a' && p[n] <= 'z') || (p[n] >= 'A' && p[n] <= 'Z') ||
           (n && ((p[n] >= '0' && p[n] <= '9') || p[n] == '+' || p[n] == '-' || p[n] == '.')))
        n++;
    return n >= 2 && p[n] == ':';
}

/* The file's path from the host's location, malloc'ed; NULL if there is none to read */
static char *file_path(const char *location, int uri) {
    const char *p = location;
    char *path, *out;
    size_t n;
    if (!location || !*location) return NULL;
    if (strncmp(p, "file:", 5) == 0) {
        uri = 1;
        p += 5;
    } else if (uri && has_scheme(p)) {
        return NULL; /* another scheme: nothing this FMU can open */
    }
    if (uri && strncmp(p, "//", 2) == 0) {
        p += 2;
        if (strncmp(p, "localhost/", 10) == 0)
            p += 9;
        else if (*p != '/')
            return NULL; /* a file on another host */
    }
#if defined(_WIN32)
    if (uri && p[0] == '/' && p[1] && p[2] == ':') p++; /* file:///C:/... */
#endif
    n = strlen(p);
    path = malloc(n + sizeof RF_START_VALUES_FILE + 2);
    if (!path) return NULL;
    for (out = path; *p; p++) {
        static const char hex[] = "0123456789abcdef0123456789ABCDEF";
        const char *hi, *lo;
        if (uri && p[0] == '%' && p[1] && p[2] && (hi = strchr(hex, p[1])) && (lo = strchr(hex, p[2]))) {
            *out++ = (char)((((hi - hex) & 15) << 4) | ((lo - hex) & 15));
            p += 2;
        } else {
            *out++ = *p;
        }
    }
    if (out == path || (out[-1] != '/' && out[-1] != '\\')) *out++ = '/';
    strcpy(out, RF_START_VALUES_FILE);
    return path;
}

static uint64_t fnv1a(uint64_t h, const unsigned char *bytes, size_t size) {
    size_t i;
    for (i = 0; i < size; i++) {
        h ^= bytes[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

void rf_copy_guid(const char *guid, const unsigned char *bytes, size_t size, char out[RF_GUID_SIZE]) {
    uint64_t h[2];
    char hex[33];
    int k;
    h[0] = 0xcbf29ce484222325ull;
    for (k = 0; k < 2; k++) {
        if (k) h[1] = h[0];
        h[k] = fnv1a(h[k], (const unsigned char *)guid, strlen(guid) + 1);
        h[k] = fnv1a(h[k], bytes, size);
    }
    snprintf(hex, sizeof hex, "%016llx%016llx", (unsigned long long)h[0], (unsigned long long)h[1]);
    snprintf(out, RF_GUID_SIZE, "{%.8s-%.4s-%.4s-%.4s-%.12s}", hex, hex + 8, hex + 12, hex + 16, hex + 20);
}

void rf_read_start_values(rf_instance *inst, const char *location, int uri, char guid[RF_GUID_SIZE]) {
    rf_reader r;
    char *path = file_path(location, uri);
    FILE *file;
    char *text = NULL;
    size_t size = 0;
    guid[0] = '\0';
    if (!path) return;
    memset(&r, 0, sizeof r);
    r.inst = inst;
    r.path = path;
    file = fopen(path, "rb");
    if (!file) {
        if (errno != ENOENT && errno != ENOTDIR) fail(&r, "cannot be opened: %s", strerror(errno));
        free(path);
        return;
    }
    text = malloc(RF_START_MAX_BYTES + 1);
    r.seen = calloc((size_t)rf_M->n_variables, 1);
    if (!text || !r.seen) {
        fail(&r, "out of memory to read it");
    } else {
        size = fread(text, 1, RF_START_MAX_BYTES + 1, file);
        if (ferror(file))
            fail(&r, "cannot be read: %s", strerror(errno));
        else if (size > RF_START_MAX_BYTES)
            fail(&r, "larger than %u bytes", RF_START_MAX_BYTES);
        else if (memchr(text, '\0', size))
            fail(&r, "holds a NUL byte: not JSON text");
    }
    fclose(file);
    if (!failed(&r)) {
        r.text = text;
        r.size = size;
        rf_copy_guid(rf_M->guid, (const unsigned char *)text, size, guid);
        parse(&r);
    }
    if (failed(&r)) { /* nothing is kept of a file that is not right */
        int i;
        for (i = 0; i < rf_M->n_variables; i++) inst->starts[i] = rf_M->variables[i].start;
    }
    rf_reset(inst);
    free(r.seen);
    free(text);
    free(path);
}
