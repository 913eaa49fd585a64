#include "run/stabilise.hpp"

#include "analysis/deposit.hpp"
#include "parallel/piece.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace mdem {

StabiliseReport stabilise(const Scenario &s, World &w, const BuildProgress &progress,
                          Transport *ranks) {
    const StabiliseSpec &st = s.stabilise;
    StabiliseReport rep;
    if (st.duration <= 0.0)
        return rep;
    rep.ran = true;
    rep.bonds_start = w.bonds().formed() ? w.bonds().bonds().size() : 0;
    const bool breakable = w.bonds_breakable;
    w.hold_schedule = true;
    w.bonds_breakable = st.breakable;
    const auto check_every = static_cast<std::uint64_t>(std::max(1.0, 0.05 / s.run.dt));
    const auto total = static_cast<std::uint64_t>(std::llround(st.duration / s.run.dt));
    // Cut among ranks: the steps are the pieces', the largest speed every rank's.
    std::optional<Piece> piece;
    if (ranks)
        piece.emplace(w, *ranks);
    for (std::uint64_t k = 1; k <= total; ++k) {
        if (piece)
            piece->step();
        else
            w.step();
        if (k % check_every == 0) {
            const double v = piece ? piece->max_speed() : w.max_speed();
            if (progress)
                progress(piece ? piece->world().time() : w.time(), v);
            if (st.rest_speed > 0.0 && v < st.rest_speed) {
                rep.at_rest = true;
                break;
            }
        }
    }
    if (piece) { // the whole state on every rank; the stage's breaks are not the run's events
        std::vector<CrackEvent> stage_cracks;
        piece->gather(w, stage_cracks, true);
        piece.reset();
    }
    w.hold_schedule = false;
    w.bonds_breakable = breakable;
    rep.duration = w.time();
    rep.end_speed = w.max_speed();
    rep.bonds_end = w.bonds().formed() ? w.bonds().bonds().size() : 0;
    // Against the positions the stage started from (the reference until reset_clock below).
    rep.displaced_fraction = displaced_fraction(w.particles, s.output.displaced_threshold);
    // "Stabilised, then bonded": the bonds are formed anew by eq. 1 at the stabilised
    // positions, each passive (d = b). Kept instead, the bonds that broke in a breakable stage
    // are not the run's: it starts with those left.
    if (st.rereference && w.bonds().formed())
        w.bonds().form(w.particles, w.bonds().law(), w.def().materials.bond,
                       w.def().materials.count);
    else if (w.bonds().formed())
        w.bonds().start_counting();
    w.reset_clock();
    return rep;
}

} // namespace mdem
