// The _core module of the Python package mdem (python/mdem/__init__.py is the rest): the
// Scenario and the Simulation of the C++ library, its errors as Python exceptions, and the
// disks' state as read-only NumPy views of the Simulation's own arrays (no copy; each view's
// base is the Simulation, which it keeps alive). Stepping releases the GIL and takes it back
// at the end of the step in which a SIGINT came (Ctrl-C: KeyboardInterrupt at the end of a
// whole step; advance_to). Nothing here knows the physics; it converts and forwards.
#include "io/run_files.hpp"
#include "io/vtp_reader.hpp"
#include "mdem/mdem.hpp"
#include "run/run_directory.hpp"

#include <pybind11/numpy.h>
#include <pybind11/operators.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_set>
#include <vector>

namespace py = pybind11;
using namespace pybind11::literals;

namespace mdem {
namespace {

// The exceptions without a C++ type of their own: the base of all of mdem's, and a blow-up.
// Owned by the module (its attributes), which outlives every call that raises them.
PyObject *g_error = nullptr;
PyObject *g_blowup_error = nullptr;

py::array read_only(py::array a) {
    a.attr("setflags")("write"_a = false);
    return a;
}

// A view of `data` seen as `dtype`, with the given shape and strides (bytes), owned by
// `owner`. An empty one is a fresh empty array (NumPy allocates for a null pointer).
template <class T>
py::array view(py::handle owner, std::span<const T> data, const py::dtype &dtype,
               std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides) {
    if (data.empty())
        return read_only(py::array(dtype, shape, strides));
    return read_only(py::array(dtype, shape, strides, data.data(), owner));
}

template <class T> py::array column_view(py::handle owner, std::span<const T> data) {
    return view(owner, data, py::dtype::of<T>(), {static_cast<py::ssize_t>(data.size())},
                {static_cast<py::ssize_t>(sizeof(T))});
}

// A disk flag (0 or 1 in a byte) seen as NumPy's one-byte bool.
py::array flag_view(py::handle owner, std::span<const std::uint8_t> data) {
    return view(owner, data, py::dtype::of<bool>(), {static_cast<py::ssize_t>(data.size())},
                {py::ssize_t{1}});
}

// Two arrays of one length as the columns of an (n, 2) view: row i is (a[i], b[i]). The
// arrays are apart in memory, so the second column's stride is the distance from a to b,
// of either sign, which NumPy takes as any other stride.
py::array pair_view(py::handle owner, std::span<const double> a, std::span<const double> b) {
    const auto from = reinterpret_cast<std::uintptr_t>(a.data());
    const auto to = reinterpret_cast<std::uintptr_t>(b.data());
    const auto apart = static_cast<py::ssize_t>(to - from);
    return view(owner, a, py::dtype::of<double>(), {static_cast<py::ssize_t>(a.size()), 2},
                {static_cast<py::ssize_t>(sizeof(double)), apart});
}

// One member of every record as a NumPy array (a copy): integers as int64, enums as their
// underlying type, floating point as float64.
template <class T> auto column_type() {
    if constexpr (std::is_enum_v<T>)
        return std::underlying_type_t<T>{};
    else if constexpr (std::is_floating_point_v<T>)
        return double{};
    else
        return std::int64_t{};
}

template <class Rec, class T> py::array column(std::span<const Rec> records, T Rec::*member) {
    using Out = decltype(column_type<T>());
    py::array_t<Out> out(static_cast<py::ssize_t>(records.size()));
    auto o = out.template mutable_unchecked<1>();
    for (std::size_t k = 0; k < records.size(); ++k)
        o(static_cast<py::ssize_t>(k)) = static_cast<Out>(records[k].*member);
    return out;
}

// A table's column names, from its header line.
std::vector<std::string> header_names(std::string_view header) {
    const std::vector<std::string_view> fields = split_fields(header);
    return {fields.begin(), fields.end()};
}

// The records as a dict of columns, named by `names` in the order of `members`.
template <class Rec, class... T>
py::dict columns(std::span<const Rec> records, const std::vector<std::string> &names,
                 T Rec::*...members) {
    if (names.size() != sizeof...(members))
        throw std::logic_error("mdem._core: a table's columns and its header differ");
    py::dict d;
    std::size_t k = 0;
    ((d[py::str(names[k++])] = column(records, members)), ...);
    return d;
}

py::dict timeseries_columns(const Simulation &sim) {
    using R = TimeSeriesRow;
    return columns(std::span<const R>(sim.timeseries()), header_names(timeseries_header), &R::time,
                   &R::kinetic_energy, &R::contacts, &R::max_speed, &R::runout, &R::lost,
                   &R::bonds_intact, &R::cracks_tension, &R::cracks_shear, &R::blocks,
                   &R::largest_block_fraction, &R::displaced_fraction, &R::cracks_shear_stretched,
                   &R::cracks_shear_compressed, &R::cracks_opened_stretched);
}

py::dict probe_columns(const Simulation &sim) {
    using P = ProbeSample;
    return columns(std::span<const P>(sim.probe_samples()), header_names(probes_header), &P::time,
                   &P::probe, &P::id, &P::x, &P::z, &P::vx, &P::vz, &P::ax, &P::az);
}

// cracks.csv's numeric columns, then the break's BreakMode as a code (`break_mode`), which
// the Python layer turns into the file's `mode` and `branch` words (branch_names,
// criterion_names below).
py::dict crack_columns(const Simulation &sim, std::size_t mark) {
    using C = CrackEvent;
    std::vector<std::string> names = header_names(crack_csv_header_without_branch);
    names.back() = "break_mode";
    return columns(sim.cracks_since(std::min(mark, sim.crack_count())), names, &C::time, &C::id_i,
                   &C::id_j, &C::x, &C::z, &C::nx, &C::nz, &C::strain, &C::mode);
}

py::array bond_pairs(const Simulation &sim) {
    const std::vector<BondPair> bonds = sim.bonds();
    py::array_t<std::uint32_t> out({static_cast<py::ssize_t>(bonds.size()), py::ssize_t{2}});
    auto o = out.mutable_unchecked<2>();
    for (std::size_t k = 0; k < bonds.size(); ++k) {
        o(static_cast<py::ssize_t>(k), 0) = bonds[k].i;
        o(static_cast<py::ssize_t>(k), 1) = bonds[k].j;
    }
    return out;
}

py::dict block_dict(const Simulation &sim) {
    const BlockStats b = sim.blocks();
    return py::dict("block_of"_a = py::array_t<std::int64_t>(
                        static_cast<py::ssize_t>(b.block_of.size()), b.block_of.data()),
                    "blocks"_a = b.blocks, "largest"_a = b.largest,
                    "largest_fraction"_a = b.largest_fraction);
}

py::dict stabilise_dict(const StabiliseReport &r) {
    return py::dict("ran"_a = r.ran, "duration"_a = r.duration, "at_rest"_a = r.at_rest,
                    "end_speed"_a = r.end_speed, "bonds_start"_a = r.bonds_start,
                    "bonds_end"_a = r.bonds_end, "displaced_fraction"_a = r.displaced_fraction);
}

// The command line's words for a blow-up (app/run_driver.cpp), as the exception's message;
// the report's fields as its attributes.
[[noreturn]] void raise_blowup(const BlowupReport &b) {
    py::object e = py::reinterpret_borrow<py::object>(g_blowup_error)(b.text());
    e.attr("step") = b.step;
    e.attr("time") = b.time;
    e.attr("disk_id") = b.disk_id;
    e.attr("what") = b.what;
    e.attr("cause") = b.cause;
    PyErr_SetObject(g_blowup_error, e.ptr());
    throw py::error_already_set();
}

// The Simulations being stepped now, each by one call that released the GIL: a second
// call to step the same one (from another thread) is refused. Read and changed only with
// the GIL held.
std::unordered_set<const Simulation *> g_stepping;

class SteppingGuard {
public:
    explicit SteppingGuard(const Simulation &sim) : sim_(&sim) {
        if (!g_stepping.insert(sim_).second)
            throw std::runtime_error("this Simulation is being stepped by another thread");
    }
    SteppingGuard(const SteppingGuard &) = delete;
    SteppingGuard &operator=(const SteppingGuard &) = delete;
    ~SteppingGuard() { g_stepping.erase(sim_); }

private:
    const Simulation *sim_;
};

// SIGINT while stepping, seen without the GIL: Python's own handler of the signal only notes
// it for the interpreter, which runs the Python handler when a thread holding the GIL looks.
// Taking the GIL back after every step to look would cost each step a wait of up to the
// interpreter's switch interval (5 ms) whenever another Python thread is busy. So, while a
// call steps, a handler of ours counts the signals and then calls Python's; the stepping
// loop ends at the end of the step in which the count changed, and takes the GIL to let
// Python's handler run (KeyboardInterrupt). Installed by the first stepping call, restored by
// the last (both with the GIL held); only over a handler that is a function (Python's), not
// SIG_DFL or SIG_IGN.
std::atomic<std::uint64_t> g_interrupts{0};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "a signal handler stores to it");
struct sigaction g_python_handler {};
int g_watching = 0;
bool g_installed = false;

extern "C" void count_interrupt(int sig, siginfo_t *info, void *context) {
    g_interrupts.fetch_add(1, std::memory_order_relaxed);
    if ((g_python_handler.sa_flags & SA_SIGINFO) != 0)
        g_python_handler.sa_sigaction(sig, info, context);
    else
        g_python_handler.sa_handler(sig);
}

class InterruptWatch {
public:
    InterruptWatch() {
        if (g_watching++ > 0 || sigaction(SIGINT, nullptr, &g_python_handler) != 0)
            return;
        const bool function =
            (g_python_handler.sa_flags & SA_SIGINFO) != 0 ||
            (g_python_handler.sa_handler != SIG_DFL && g_python_handler.sa_handler != SIG_IGN);
        if (!function)
            return;
        struct sigaction ours = g_python_handler;
        ours.sa_flags |= SA_SIGINFO;
        ours.sa_sigaction = count_interrupt;
        g_installed = sigaction(SIGINT, &ours, nullptr) == 0;
    }
    InterruptWatch(const InterruptWatch &) = delete;
    InterruptWatch &operator=(const InterruptWatch &) = delete;
    ~InterruptWatch() {
        if (--g_watching == 0 && g_installed) {
            sigaction(SIGINT, &g_python_handler, nullptr);
            g_installed = false;
        }
    }
};

// How long a stepping call runs without the GIL at most before it takes it back to run the
// Python handlers of other signals than SIGINT (whose handler ends the stretch at once).
constexpr std::chrono::milliseconds gil_free_stretch{50};

// Steps to step `target`, one whole step at a time, with the GIL released: it is taken back
// at the end of the step in which a SIGINT came (Ctrl-C: KeyboardInterrupt, the state that of
// a whole step) and at least every gil_free_stretch, and then the pending signals' Python
// handlers run. Returns how the last step ended; a blow-up raises BlowupError.
RunEnd advance_to(Simulation &sim, std::uint64_t target) {
    const SteppingGuard guard(sim);
    const InterruptWatch watch;
    RunEnd end = RunEnd::finished;
    while (sim.steps() < target && end == RunEnd::finished) {
        {
            py::gil_scoped_release release;
            const std::uint64_t seen = g_interrupts.load(std::memory_order_relaxed);
            const auto stretch_end = std::chrono::steady_clock::now() + gil_free_stretch;
            do
                end = sim.step(1);
            while (sim.steps() < target && end == RunEnd::finished &&
                   g_interrupts.load(std::memory_order_relaxed) == seen &&
                   std::chrono::steady_clock::now() < stretch_end);
        }
        if (PyErr_CheckSignals() != 0)
            throw py::error_already_set();
    }
    if (end == RunEnd::blew_up)
        raise_blowup(*sim.blowup());
    return end;
}

// Scenario[key] = value: a Python bool, int, float or str to the C++ overload of its type
// (bool first: a bool is an int in Python).
void set_key(Scenario &s, std::string_view key, const py::handle &value) {
    if (PyBool_Check(value.ptr()))
        s.set(key, value.cast<bool>());
    else if (py::isinstance<py::int_>(value))
        s.set(key, value.cast<std::int64_t>());
    else if (py::isinstance<py::float_>(value))
        s.set(key, value.cast<double>());
    else if (py::isinstance<py::str>(value))
        s.set(key, value.cast<std::string>());
    else
        throw py::type_error(
            std::string(key) + ": expected a bool, int, float or str, got " +
            py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>());
}

void bind_errors(py::module_ &m) {
    g_error = PyErr_NewException("mdem._core.Error", PyExc_RuntimeError, nullptr);
    m.attr("Error") = py::reinterpret_steal<py::object>(g_error);
    const py::handle base(g_error);
    py::register_exception<ScenarioError>(m, "ScenarioError", base);
    py::register_exception<BuildError>(m, "BuildError", base);
    const auto &io = py::register_exception<IoError>(m, "IoError", base);
    // Registered after IoError, so tried before it.
    py::register_exception<CheckpointError>(m, "CheckpointError", io.ptr());
    g_blowup_error = PyErr_NewException("mdem._core.BlowupError", g_error, nullptr);
    m.attr("BlowupError") = py::reinterpret_steal<py::object>(g_blowup_error);
}

void bind_scenario(py::module_ &m) {
    py::class_<Scenario>(m, "Scenario")
        .def(py::init<>())
        .def_static(
            "load",
            [](const std::filesystem::path &path, const std::vector<std::string> &overrides) {
                return Scenario::load(path.string(), overrides);
            },
            "path"_a, "overrides"_a = std::vector<std::string>{})
        .def_static("from_toml", &Scenario::from_toml, "text"_a, "source_name"_a = "scenario.toml",
                    "overrides"_a = std::vector<std::string>{})
        .def("__getitem__", &Scenario::get, "key"_a, "A key's value as the TOML file holds it.")
        .def("__setitem__", &set_key, "key"_a, "value"_a,
             "Sets a key with the checks and messages of `mdem run --set`.")
        .def("keys", [](const Scenario &) { return Scenario::keys(); })
        .def("toml", &Scenario::toml, "The resolved scenario as TOML (every key).")
        .def("copy", [](const Scenario &s) { return s; })
        .def("__copy__", [](const Scenario &s) { return s; })
        .def(
            "__deepcopy__", [](const Scenario &s, const py::dict &) { return s; }, "memo"_a)
        .def(py::self == py::self)
        .def_readwrite("name", &Scenario::name)
        .def_readwrite("path", &Scenario::path);
}

template <class T> auto span_of(std::span<const T> (Simulation::*get)() const) {
    return [get](const py::object &self) {
        return column_view(self, (self.cast<const Simulation &>().*get)());
    };
}

void bind_simulation(py::module_ &m) {
    py::enum_<RunEnd>(m, "RunEnd")
        .value("finished", RunEnd::finished)
        .value("stop_requested", RunEnd::stop_requested)
        .value("stop_at", RunEnd::stop_at)
        .value("blew_up", RunEnd::blew_up);
    py::class_<ResumeFrom>(m, "ResumeFrom")
        .def(py::init<std::filesystem::path, std::filesystem::path>(), "scenario_toml"_a,
             "checkpoint"_a);

    py::class_<Simulation>(m, "Simulation")
        .def(py::init([](const Scenario &scenario, bool force) {
                 Scenario s = scenario; // copied with the GIL held
                 SimulationOptions opt;
                 opt.force = force;
                 py::gil_scoped_release release;
                 return Simulation(std::move(s), opt);
             }),
             "scenario"_a, "force"_a = false)
        .def(py::init([](const ResumeFrom &from) {
                 py::gil_scoped_release release;
                 return Simulation(from);
             }),
             "resume_from"_a)
        .def_property_readonly(
            "scenario", [](const Simulation &s) { return s.scenario(); },
            "A copy of the scenario it runs.")
        .def_property_readonly("time", &Simulation::time)
        .def_property_readonly("steps", &Simulation::steps)
        .def_property_readonly("dt", &Simulation::dt)
        .def_property_readonly("total_steps", &Simulation::total_steps)
        .def_property_readonly("stability_limit", &Simulation::stability_limit)
        .def_property_readonly("warnings", &Simulation::warnings)
        .def_property_readonly("stabilised",
                               [](const Simulation &s) { return stabilise_dict(s.stabilised()); })
        .def("__len__", &Simulation::size)
        .def_property_readonly("positions",
                               [](const py::object &self) {
                                   const auto &s = self.cast<const Simulation &>();
                                   return pair_view(self, s.x(), s.z());
                               })
        .def_property_readonly("velocities",
                               [](const py::object &self) {
                                   const auto &s = self.cast<const Simulation &>();
                                   return pair_view(self, s.vx(), s.vz());
                               })
        .def_property_readonly("radii", span_of(&Simulation::radius))
        .def_property_readonly("rotation", span_of(&Simulation::rotation))
        .def_property_readonly("angular_velocity", span_of(&Simulation::angular_velocity))
        .def_property_readonly("ids", span_of(&Simulation::ids))
        .def_property_readonly("fixed",
                               [](const py::object &self) {
                                   return flag_view(self, self.cast<const Simulation &>().fixed());
                               })
        .def_property_readonly("active",
                               [](const py::object &self) {
                                   return flag_view(self, self.cast<const Simulation &>().active());
                               })
        .def_property_readonly("bonds", &bond_pairs)
        .def("blocks", &block_dict)
        .def("_summary_json", [](const Simulation &s) { return summary_json(s.summary()); })
        .def_property_readonly("crack_count", &Simulation::crack_count)
        .def("_crack_columns", &crack_columns, "mark"_a)
        .def_property_readonly("probes", &probe_columns)
        .def_property_readonly("probe_disks", &Simulation::probes)
        .def_property_readonly("timeseries", &timeseries_columns)
        .def(
            "step", [](Simulation &s, std::uint64_t n) { return advance_to(s, s.steps() + n); },
            "n"_a = 1, "Takes n steps (fewer if a stop is requested); returns a RunEnd.")
        .def(
            "run_until",
            [](Simulation &s, double t) {
                const double k = std::round(t / s.dt());
                return k <= static_cast<double>(s.steps())
                           ? RunEnd::finished
                           : advance_to(s, static_cast<std::uint64_t>(k));
            },
            "t"_a, "Steps to step round(t / dt), nothing if already past; returns a RunEnd.")
        .def("_advance_to", &advance_to, "target"_a)
        .def("checkpoint", &Simulation::checkpoint, "path"_a,
             "Writes the whole state to `path`, atomically (Simulation.resume reads it).")
        .def("write_run", &Simulation::write_run, "dir"_a, "overwrite"_a = false,
             "Makes `dir` the run directory of `mdem run` for this run (docs/api.md).")
        .def("request_stop", &Simulation::request_stop,
             "Asks the stepping call to return at the end of its step (any thread).")
        .def_property_readonly("stop_requested", &Simulation::stop_requested)
        .def_property_readonly("wall_seconds", &Simulation::wall_seconds)
        .def_property_readonly("steps_run", &Simulation::steps_run);
}

std::vector<std::string> mode_words(std::string_view (*word)(BreakMode)) {
    std::vector<std::string> out;
    for (const BreakMode b : {BreakMode::none, BreakMode::tension, BreakMode::shear_stretched,
                              BreakMode::shear_compressed})
        out.emplace_back(word(b));
    return out;
}

} // namespace
} // namespace mdem

PYBIND11_MODULE(_core, m) {
    using namespace mdem;
    m.doc() = "mdem's C++ library; use the package mdem, which wraps it";
    bind_errors(m);
    bind_scenario(m);
    bind_simulation(m);
    m.def("set_threads", &set_thread_count, "n"_a,
          "The threads of the following steps; n <= 0: the default (the machine's cores, or "
          "OMP_NUM_THREADS). The results are the same bit for bit for any count.");
    m.def("threads", &thread_count, "The number of threads the steps use.");
    m.attr("version") = mdem::version;
    m.attr("git_hash") = mdem::git_hash;
    // Indexed by a BreakMode's value: cracks.csv's words for the branch and the criterion.
    m.attr("branch_names") = mode_words([](BreakMode b) { return branch_name(b); });
    m.attr("criterion_names") = mode_words([](BreakMode b) { return criterion_name(b); });
}
