/* SPDX-License-Identifier: MIT */
/* plot.c: SVG plot of joint angles, one panel per joint (measured black, estimate red). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "plot.h"

#define W 900.0
#define PANEL_H 260.0
#define ML 60.0
#define MR 20.0
#define MT 30.0
#define MB 40.0

static void esc(emgss_io_writer *w, const char *s)
{
    for (; s && *s; s++) {
        if (*s == '<') emgss_io_writer_puts(w, "&lt;");
        else if (*s == '>') emgss_io_writer_puts(w, "&gt;");
        else if (*s == '&') emgss_io_writer_puts(w, "&amp;");
        else emgss_io_writer_write(w, s, 1);
    }
}

static void polyline(emgss_io_writer *w, const double *v, size_t n, unsigned nj, unsigned j, double x0, double y0,
                     double pw, double ph, double lo, double hi, double t_end, double frame_s, const char *color)
{
    char buf[96];
    emgss_io_writer_puts(w, "<polyline fill=\"none\" stroke-width=\"1.2\" stroke=\"");
    emgss_io_writer_puts(w, color);
    emgss_io_writer_puts(w, "\" points=\"");
    /* at most ~2000 points per line: decimate long sessions */
    size_t step = n > 2000 ? n / 2000 : 1;
    for (size_t k = 0; k < n; k += step) {
        double val = v[k * nj + j];
        if (!isfinite(val)) continue;
        double x = x0 + pw * ((double)(k + 1) * frame_s) / t_end;
        double y = y0 + ph * (1.0 - (val - lo) / (hi - lo));
        int len = snprintf(buf, sizeof buf, "%.1f,%.1f ", x, y);
        emgss_io_writer_write(w, buf, (size_t)len);
    }
    emgss_io_writer_puts(w, "\"/>\n");
}

/* The +-2 sigma band: a closed polygon along est + 2 sd and back along est - 2 sd. */
static void band(emgss_io_writer *w, const double *v, const double *sd, size_t n, unsigned nj, unsigned j, double x0,
                 double y0, double pw, double ph, double lo, double hi, double t_end, double frame_s)
{
    char buf[96];
    size_t step = n > 2000 ? n / 2000 : 1;
    emgss_io_writer_puts(w, "<polygon fill=\"#d62728\" fill-opacity=\"0.18\" stroke=\"none\" points=\"");
    for (int side = 0; side < 2; side++)
        for (size_t i = 0; i < n; i += step) {
            size_t k = side ? n - 1 - i : i;
            double val = v[k * nj + j] + (side ? -2.0 : 2.0) * sd[k * nj + j];
            if (!isfinite(val)) continue;
            if (val < lo) val = lo;
            if (val > hi) val = hi;
            double x = x0 + pw * ((double)(k + 1) * frame_s) / t_end;
            double y = y0 + ph * (1.0 - (val - lo) / (hi - lo));
            int len = snprintf(buf, sizeof buf, "%.1f,%.1f ", x, y);
            emgss_io_writer_write(w, buf, (size_t)len);
        }
    emgss_io_writer_puts(w, "\"/>\n");
}

int cli_plot_svg(const char *path, const char *title, double frame_s, size_t n, unsigned nj,
                 const char *const *names, const double *est, const double *est_sd, const double *meas)
{
    emgss_io_writer w;
    emgss_io_err err;
    char buf[512];
    if (emgss_io_writer_open(&w, path, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    double H = MT + nj * (PANEL_H + MB);
    int len = snprintf(buf, sizeof buf,
                       "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
                       "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n<text x=\"%.0f\" y=\"18\">",
                       W, H, ML);
    emgss_io_writer_write(&w, buf, (size_t)len);
    esc(&w, title);
    emgss_io_writer_puts(&w, " (black: measured, red: estimate with its +-2 sigma band)</text>\n");
    double t_end = (double)(n ? n : 1) * frame_s;
    for (unsigned j = 0; j < nj; j++) {
        double lo = CLI_INF, hi = -CLI_INF;
        for (size_t k = 0; k < n; k++) {
            double v = est[k * nj + j];
            if (isfinite(v)) { lo = v < lo ? v : lo; hi = v > hi ? v : hi; }
            if (meas && isfinite(meas[k * nj + j])) { v = meas[k * nj + j]; lo = v < lo ? v : lo; hi = v > hi ? v : hi; }
        }
        if (!(hi > lo)) { lo = isfinite(lo) ? lo - 1 : -1; hi = lo + 2; }
        double pad = 0.05 * (hi - lo);
        lo -= pad;
        hi += pad;
        double x0 = ML, y0 = MT + j * (PANEL_H + MB), pw = W - ML - MR, ph = PANEL_H;
        len = snprintf(buf, sizeof buf, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" stroke=\"#888\"/>\n",
                       x0, y0, pw, ph);
        emgss_io_writer_write(&w, buf, (size_t)len);
        for (int tick = 0; tick <= 4; tick++) {
            double v = lo + (hi - lo) * tick / 4.0, y = y0 + ph * (1.0 - tick / 4.0);
            len = snprintf(buf, sizeof buf, "<text x=\"%.0f\" y=\"%.0f\" text-anchor=\"end\">%.0f</text>\n", x0 - 6, y + 4, v);
            emgss_io_writer_write(&w, buf, (size_t)len);
            double t = t_end * tick / 4.0, x = x0 + pw * tick / 4.0;
            len = snprintf(buf, sizeof buf, "<text x=\"%.0f\" y=\"%.0f\" text-anchor=\"middle\">%.1f s</text>\n", x, y0 + ph + 16, t);
            emgss_io_writer_write(&w, buf, (size_t)len);
        }
        len = snprintf(buf, sizeof buf, "<text x=\"%.0f\" y=\"%.0f\">", x0 + 6, y0 + 16);
        emgss_io_writer_write(&w, buf, (size_t)len);
        esc(&w, names && names[j] ? names[j] : "joint");
        emgss_io_writer_puts(&w, " angle (deg)</text>\n");
        if (est_sd) band(&w, est, est_sd, n, nj, j, x0, y0, pw, ph, lo, hi, t_end, frame_s);
        if (meas) polyline(&w, meas, n, nj, j, x0, y0, pw, ph, lo, hi, t_end, frame_s, "black");
        polyline(&w, est, n, nj, j, x0, y0, pw, ph, lo, hi, t_end, frame_s, "#d62728");
    }
    emgss_io_writer_puts(&w, "</svg>\n");
    if (emgss_io_writer_close(&w, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    return 0;
}
