/* SPDX-License-Identifier: MIT */
/* plot.c: SVG figure of joint angles, one panel per joint (measured black, estimate red). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "plot.h"

/* Layout in px: figure width, header (title, subtitle, legend), per panel a strip above it
 * (joint name, scores), its plot height and the space under it (tick labels, the time axis
 * title), margins left (tick labels and the rotated axis title) and right. */
#define FIG_W 1000.0
#define HEAD_H 70.0
#define STRIP_H 26.0
#define PANEL_H 250.0
#define PANEL_GAP 56.0
#define ML 78.0
#define MR 24.0
#define MAX_POINTS 5000u

#define C_EST "#c0392b"
#define C_MEAS "#111111"
#define C_GRID "#e3e3e3"
#define C_SKIP "#9e9e9e"

static void pf(emgss_io_writer *w, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (len > 0) emgss_io_writer_write(w, buf, (size_t)len < sizeof buf ? (size_t)len : sizeof buf - 1);
}

static void esc(emgss_io_writer *w, const char *s)
{
    for (; s && *s; s++) {
        if (*s == '<') emgss_io_writer_puts(w, "&lt;");
        else if (*s == '>') emgss_io_writer_puts(w, "&gt;");
        else if (*s == '&') emgss_io_writer_puts(w, "&amp;");
        else if (*s == '"') emgss_io_writer_puts(w, "&quot;");
        else if ((unsigned char)*s < 0x20) emgss_io_writer_puts(w, " "); /* not allowed in XML 1.0 */
        else emgss_io_writer_write(w, s, 1);
    }
}

/* A round tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over range. */
static double nice_step(double range, double target)
{
    double raw = range / target, mag = pow(10.0, floor(log10(raw))), f = raw / mag;
    return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

/* Decimals enough to tell ticks `step` apart. */
static int tick_decimals(double step)
{
    int d = (int)-floor(log10(step) + 1e-9);
    return d < 0 ? 0 : d > 6 ? 6 : d;
}

/* A panel's data area and value range. */
typedef struct panel {
    double x0, y0, w, h;       /* px */
    double t_end;              /* s: the x axis is [0, t_end] */
    double lo, hi, step;       /* deg: y range, rounded to multiples of step */
} panel;

static double px_x(const panel *g, double t) { return g->x0 + g->w * t / g->t_end; }
static double px_y(const panel *g, double v) { return g->y0 + g->h * (1.0 - (v - g->lo) / (g->hi - g->lo)); }

/* The y range of joint j: estimate +- 2 SD and measured over the scored frames (all frames
 * when none is scored), rounded out to the tick step. */
static void y_range(const cli_plot *p, unsigned j, panel *g)
{
    const unsigned nj = p->n_joints;
    double lo = CLI_INF, hi = -CLI_INF;
    const size_t first = p->skip_start < p->n ? p->skip_start : 0;
    for (size_t k = first; k < p->n; k++) {
        const double e = p->est[k * nj + j], s = p->est_sd ? p->est_sd[k * nj + j] : 0.0;
        const double m = p->meas ? p->meas[k * nj + j] : CLI_NAN;
        const double v[3] = {isfinite(s) ? e - 2.0 * s : e, isfinite(s) ? e + 2.0 * s : e, m};
        for (int i = 0; i < 3; i++)
            if (isfinite(v[i])) { lo = v[i] < lo ? v[i] : lo; hi = v[i] > hi ? v[i] : hi; }
    }
    if (!isfinite(lo)) { lo = -1.0; hi = 1.0; }
    if (hi - lo < 1e-6) { lo -= 1.0; hi += 1.0; }
    g->step = nice_step(hi - lo, 5.0);
    g->lo = floor(lo / g->step) * g->step;
    g->hi = ceil(hi / g->step) * g->step;
}

/* One series as a path (broken at NaN; at most MAX_POINTS points), or with sd its +-2 SD band
 * as a filled path of closed pieces between NaNs. */
static void series(emgss_io_writer *w, const cli_plot *p, const panel *g, unsigned j, const double *v, const double *sd,
                   const char *attrs)
{
    const unsigned nj = p->n_joints;
    const size_t step = p->n > MAX_POINTS ? (p->n + MAX_POINTS - 1) / MAX_POINTS : 1;
    pf(w, "<path %s d=\"", attrs);
    for (size_t a = 0; a < p->n;) {
        while (a < p->n && !(isfinite(v[a * nj + j]) && (!sd || isfinite(sd[a * nj + j])))) a++;
        size_t b = a;
        while (b < p->n && isfinite(v[b * nj + j]) && (!sd || isfinite(sd[b * nj + j]))) b++;
        if (b > a) {
            /* the piece [a, b): forward along v (+ 2 sd), back along v - 2 sd */
            for (size_t k = a;;) {
                double t = (double)(k + 1) * p->frame_s, y = v[k * nj + j] + (sd ? 2.0 * sd[k * nj + j] : 0.0);
                pf(w, "%s%.1f %.1f", k == a ? "M" : " L", px_x(g, t), px_y(g, y));
                if (k == b - 1) break;
                k = k + step < b - 1 ? k + step : b - 1;
            }
            if (sd) {
                for (size_t k = b - 1;;) {
                    double t = (double)(k + 1) * p->frame_s, y = v[k * nj + j] - 2.0 * sd[k * nj + j];
                    pf(w, " L%.1f %.1f", px_x(g, t), px_y(g, y));
                    if (k == a) break;
                    k = k > a + step ? k - step : a;
                }
                emgss_io_writer_puts(w, " Z");
            }
            emgss_io_writer_puts(w, " ");
        }
        a = b;
    }
    emgss_io_writer_puts(w, "\"/>\n");
}

/* Gridlines, tick labels and the axis titles of one panel. */
static void axes(emgss_io_writer *w, const cli_plot *p, const panel *g, unsigned j)
{
    const int yd = tick_decimals(g->step);
    const long n_y = lround((g->hi - g->lo) / g->step);
    for (long i = 0; i <= n_y; i++) {
        const double v = g->lo + (double)i * g->step;
        const double y = px_y(g, v), shown = fabs(v) < 1e-9 * g->step ? 0.0 : v;
        pf(w, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"" C_GRID "\"/>\n", g->x0, g->x0 + g->w, y, y);
        pf(w, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.*f</text>\n", g->x0 - 7, y + 4, yd, shown);
    }
    const double ts = nice_step(g->t_end, 10.0);
    const int td = tick_decimals(ts);
    const long n_t = (long)floor(g->t_end / ts + 1e-9);
    for (long i = 0; i <= n_t; i++) {
        const double t = (double)i * ts, x = px_x(g, t);
        pf(w, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"" C_GRID "\"/>\n", x, x, g->y0, g->y0 + g->h);
        pf(w, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%.*f</text>\n", x, g->y0 + g->h + 17, td, t);
    }
    pf(w, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">time (s)</text>\n", g->x0 + g->w / 2, g->y0 + g->h + 38);
    const char *name = p->joint_names && p->joint_names[j] ? p->joint_names[j] : "joint";
    pf(w, "<text transform=\"translate(%.1f %.1f) rotate(-90)\" text-anchor=\"middle\">", g->x0 - 52, g->y0 + g->h / 2);
    esc(w, name);
    emgss_io_writer_puts(w, " angle (deg)</text>\n");
}

/* The strip above the panel: the joint's name at the left, its scores in the right corner. */
static void strip(emgss_io_writer *w, const cli_plot *p, const panel *g, unsigned j)
{
    pf(w, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"14\" font-weight=\"bold\">", g->x0, g->y0 - 8);
    esc(w, p->joint_names && p->joint_names[j] ? p->joint_names[j] : "joint");
    emgss_io_writer_puts(w, "</text>\n");
    if (!p->meas || !p->rmse_deg || !p->cc) return;
    char txt[96];
    if (isfinite(p->rmse_deg[j]))
        snprintf(txt, sizeof txt, "RMSE %.2f deg, CC %.3f", p->rmse_deg[j], p->cc[j]);
    else
        snprintf(txt, sizeof txt, "not scored (too few frames with a measured angle)");
    pf(w, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\" font-size=\"14\" font-weight=\"bold\">%s</text>\n",
       g->x0 + g->w, g->y0 - 8, txt);
}

static void draw_panel(emgss_io_writer *w, const cli_plot *p, unsigned j)
{
    panel g = {ML, HEAD_H + STRIP_H + j * (STRIP_H + PANEL_H + PANEL_GAP), FIG_W - ML - MR, PANEL_H, 1, 0, 1, 1};
    g.t_end = p->n ? (double)p->n * p->frame_s : 1.0;
    y_range(p, j, &g);
    pf(w, "<clipPath id=\"clip%u\"><rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\"/></clipPath>\n", j, g.x0,
       g.y0, g.w, g.h);
    axes(w, p, &g, j);
    if (p->skip_start > 0) {
        const double xs = px_x(&g, (double)(p->skip_start < p->n ? p->skip_start : p->n) * p->frame_s);
        pf(w, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"" C_SKIP "\" fill-opacity=\"0.22\"/>\n",
           g.x0, g.y0, xs - g.x0, g.h);
        pf(w, "<text x=\"%.1f\" y=\"%.1f\" fill=\"#555555\" font-size=\"11\">not scored</text>\n", g.x0 + 4, g.y0 + g.h - 6);
    }
    pf(w, "<g clip-path=\"url(#clip%u)\">\n", j);
    if (p->est_sd) series(w, p, &g, j, p->est, p->est_sd, "fill=\"" C_EST "\" fill-opacity=\"0.18\" stroke=\"none\"");
    if (p->meas) series(w, p, &g, j, p->meas, NULL, "fill=\"none\" stroke=\"" C_MEAS "\" stroke-width=\"1.4\"");
    series(w, p, &g, j, p->est, NULL, "fill=\"none\" stroke=\"" C_EST "\" stroke-width=\"1.4\"");
    emgss_io_writer_puts(w, "</g>\n");
    pf(w, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"#555555\"/>\n", g.x0, g.y0,
       g.w, g.h);
    strip(w, p, &g, j);
}

/* The legend, right-aligned in the header: swatch and label per item shown. */
static void legend(emgss_io_writer *w, const cli_plot *p)
{
    const char *label[4] = {"measured", "estimate", "estimate +- 2 SD", "not scored"};
    const int shown[4] = {p->meas != NULL, 1, p->est_sd != NULL, p->skip_start > 0};
    double x = FIG_W - MR, y = 26;
    for (int i = 3; i >= 0; i--) {
        if (!shown[i]) continue;
        x -= 7.8 * (double)strlen(label[i]) + 52;
        if (i < 2)
            pf(w, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2.4\"/>\n", x, x + 26,
               y - 4, y - 4, i == 0 ? C_MEAS : C_EST);
        else
            pf(w, "<rect x=\"%.1f\" y=\"%.1f\" width=\"26\" height=\"12\" fill=\"%s\" fill-opacity=\"%s\"/>\n", x, y - 10,
               i == 2 ? C_EST : C_SKIP, i == 2 ? "0.18" : "0.22");
        pf(w, "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", x + 32, y, label[i]);
    }
}

int cli_plot_svg(const char *path, const cli_plot *p)
{
    emgss_io_writer w;
    emgss_io_err err;
    if (emgss_io_writer_open(&w, path, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    const double fig_h = HEAD_H + p->n_joints * (STRIP_H + PANEL_H + PANEL_GAP);
    pf(&w, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
           "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
           "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"13\">\n"
           "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
       FIG_W, fig_h, FIG_W, fig_h);
    pf(&w, "<text x=\"%.0f\" y=\"26\" font-size=\"18\" font-weight=\"bold\">", ML);
    esc(&w, p->path ? cli_base_name(p->path) : NULL);
    emgss_io_writer_puts(&w, "</text>\n");
    if (p->subtitle) {
        pf(&w, "<text x=\"%.0f\" y=\"46\" fill=\"#444444\">", ML);
        esc(&w, p->subtitle);
        emgss_io_writer_puts(&w, "</text>\n");
    }
    legend(&w, p);
    for (unsigned j = 0; j < p->n_joints; j++) draw_panel(&w, p, j);
    emgss_io_writer_puts(&w, "</svg>\n");
    if (emgss_io_writer_close(&w, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    return 0;
}
