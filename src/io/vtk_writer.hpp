// VTK XML output for ParaView: PolyData (.vtp) frames of the disks and the .pvd collection
// that strings frames into a time series. VtpBuilder assembles one PolyData piece (points,
// vertex and line cells, point, cell and field arrays) in the binary base64 encoding with
// UInt64 headers; particles_to_vtp fills it from a ParticleStore. This file returns text
// only: writing it to disk is write_file_atomic's job, and it decides no output schedule.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/particle_store.hpp"

namespace mdem {

// Standard base64 (RFC 4648, alphabet A-Z a-z 0-9 + /, '=' padding, no line breaks).
std::string base64_encode(std::string_view bytes);

// Builds one VTK XML PolyData piece. Arrays are checked against the point and cell counts
// when str() is called (std::logic_error on a mismatch). Cells follow VTK's order: all
// vertex cells first, then all line cells, so a cell array has one tuple per vertex cell
// followed by one per line cell.
class VtpBuilder {
public:
    // Point coordinates as (x, y, z) triples.
    void set_points(std::vector<double> xyz);
    // One vertex cell per listed point index (so that points render as glyph-able cells).
    void set_verts(std::vector<std::int64_t> point_indices);
    // One vertex cell per point, for every point set so far.
    void set_verts_all_points();
    // One two-point line cell per pair (point_pairs[2k], point_pairs[2k + 1]).
    void set_lines(std::vector<std::int64_t> point_pairs);

    void add_point_array(std::string name, int components, std::span<const double> data);
    void add_point_array(std::string name, int components, std::span<const std::int64_t> data);
    void add_point_array(std::string name, int components, std::span<const std::uint8_t> data);
    void add_cell_array(std::string name, int components, std::span<const double> data);
    void add_cell_array(std::string name, int components, std::span<const std::int64_t> data);
    void add_cell_array(std::string name, int components, std::span<const std::uint8_t> data);
    // A whole-dataset array, e.g. ParaView's "TimeValue".
    void add_field_array(std::string name, std::span<const double> data);

    std::size_t point_count() const { return points_.size() / 3; }
    std::size_t cell_count() const { return verts_.size() + lines_.size() / 2; }

    // The complete .vtp document.
    std::string str() const;

private:
    struct Array {
        std::string name;
        std::string_view type; // VTK type name: Float64, Int64, UInt8
        int components;
        std::size_t tuples;
        std::string bytes; // raw little-endian values
    };
    template <class T>
    static Array make_array(std::string name, int components, std::span<const T> data);

    std::vector<double> points_;
    std::vector<std::int64_t> verts_;
    std::vector<std::int64_t> lines_;
    std::vector<Array> point_arrays_, cell_arrays_, field_arrays_;
};

// A frame of the disks at the given time: one point (x, 0, z) and one vertex cell per
// active disk, fixed ones included (the `fixed` array tells them apart); y is the cylinder
// axis. Point arrays: radius, velocity (3), speed, displacement (3, from x0, z0),
// displacement_magnitude, rotation, angular_velocity, id (Int64), fixed (UInt8); field
// array TimeValue.
VtpBuilder particles_vtp_builder(const ParticleStore &p, double time);
std::string particles_to_vtp(const ParticleStore &p, double time);

// A ParaView collection (.pvd): one DataSet per (time, file name relative to the .pvd).
// Throws std::invalid_argument on a non-finite time.
std::string pvd_collection(const std::vector<std::pair<double, std::string>> &time_and_file);

} // namespace mdem
