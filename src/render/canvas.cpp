#include "render/canvas.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace mdem::render_detail {

namespace {

cairo_status_t append_png(void *closure, const unsigned char *data, unsigned int length) {
    static_cast<std::string *>(closure)->append(reinterpret_cast<const char *>(data), length);
    return CAIRO_STATUS_SUCCESS;
}

} // namespace

Canvas::Canvas(int w, int h) : w_(w), h_(h) {
    if (w < 1 || h < 1 || w > 32767 || h > 32767)
        throw RenderError("picture size " + std::to_string(w) + " x " + std::to_string(h) +
                          " px is out of range (1 to 32767)");
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
        const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
        cairo_surface_destroy(surface_);
        throw RenderError("cairo: cannot create a " + std::to_string(w) + " x " +
                          std::to_string(h) + " px picture: " + why);
    }
    cr_ = cairo_create(surface_);
    cairo_set_source_rgb(cr_, 1.0, 1.0, 1.0);
    cairo_paint(cr_);
}

Canvas::~Canvas() {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
}

void Canvas::colour(Rgb c, double alpha) const {
    if (alpha >= 1.0)
        cairo_set_source_rgb(cr_, c.r, c.g, c.b);
    else
        cairo_set_source_rgba(cr_, c.r, c.g, c.b, alpha);
}

void Canvas::line(double x0, double y0, double x1, double y1) const {
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_stroke(cr_);
}

void Canvas::text(double x, double y, std::string_view s, double size, HAlign h, VAlign v,
                  bool bold) const {
    const std::string str(s);
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, str.c_str(), &e);
    cairo_font_extents_t fe;
    cairo_font_extents(cr_, &fe);
    double dx = 0.0;
    if (h == HAlign::centre)
        dx = -0.5 * e.x_advance;
    else if (h == HAlign::right)
        dx = -e.x_advance;
    double dy = 0.0; // baseline
    if (v == VAlign::top)
        dy = fe.ascent * 0.82;
    else if (v == VAlign::middle)
        dy = 0.36 * size;
    else if (v == VAlign::bottom)
        dy = -fe.descent * 0.6;
    cairo_move_to(cr_, x + dx, y + dy);
    cairo_show_text(cr_, str.c_str());
    cairo_new_path(cr_);
}

double Canvas::text_width(std::string_view s, double size, bool bold) const {
    const std::string str(s);
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, str.c_str(), &e);
    return e.x_advance;
}

std::string Canvas::png() const {
    cairo_surface_flush(surface_);
    std::string out;
    const cairo_status_t st = cairo_surface_write_to_png_stream(surface_, append_png, &out);
    if (st != CAIRO_STATUS_SUCCESS)
        throw RenderError(std::string("cairo: cannot encode the PNG: ") +
                          cairo_status_to_string(st));
    return out;
}

int decimals_for(double step) {
    if (!(step > 0.0) || !std::isfinite(step))
        return 0;
    for (int d = 0; d < 8; ++d) {
        const double scaled = step * std::pow(10.0, d);
        if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled))
            return d;
    }
    return 8;
}

std::string fixed(double value, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
    std::string s = buf;
    if (s == "-0" || (s.rfind("-0.", 0) == 0 && s.find_first_not_of("-0.") == std::string::npos))
        s.erase(0, 1); // no "-0.00"
    return s;
}

std::string tick_label(double value, double step) {
    return fixed(value, decimals_for(step));
}

} // namespace mdem::render_detail
