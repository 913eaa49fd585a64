// A cairo image surface with the few drawing helpers the pictures and plots share: colour,
// text placed by its anchor, nice tick numbers, PNG encoding into memory. Internal to
// mdem_render; cairo's types stay out of the public headers.
#pragma once

#include "render/renderer.hpp"

#include <cairo.h>

#include <string>
#include <string_view>

namespace mdem::render_detail {

enum class HAlign { left, centre, right };
enum class VAlign { top, middle, baseline, bottom };

class Canvas {
public:
    // A white RGB picture of w x h pixels. Throws RenderError if cairo cannot make it.
    Canvas(int w, int h);
    Canvas(const Canvas &) = delete;
    Canvas &operator=(const Canvas &) = delete;
    ~Canvas();

    cairo_t *cr() const { return cr_; }
    int width() const { return w_; }
    int height() const { return h_; }

    void colour(Rgb c, double alpha = 1.0) const;
    void line_width(double w) const { cairo_set_line_width(cr_, w); }
    void line(double x0, double y0, double x1, double y1) const;
    // Text of `size` px at (x, y), anchored as given.
    void text(double x, double y, std::string_view s, double size, HAlign h = HAlign::left,
              VAlign v = VAlign::baseline, bool bold = false) const;
    double text_width(std::string_view s, double size, bool bold = false) const;
    // The picture as PNG bytes. Throws RenderError.
    std::string png() const;

private:
    int w_, h_;
    cairo_surface_t *surface_ = nullptr;
    cairo_t *cr_ = nullptr;
};

// A number for a tick label with the decimals a tick step needs ("2.5", "10", "0.25").
std::string tick_label(double value, double step);
// Fixed decimals.
std::string fixed(double value, int decimals);
// Decimals that show a multiple of step exactly (0 for integer steps).
int decimals_for(double step);

} // namespace mdem::render_detail
