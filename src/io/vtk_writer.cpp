// VTK XML PolyData and PVD text, binary base64 encoding with UInt64 headers as in the VTK
// file-format specification. Owns the encoding only; no file writing, no analysis.
#include "io/vtk_writer.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace mdem {

static_assert(std::endian::native == std::endian::little,
              "the VTK writer emits the host's bytes as LittleEndian");

namespace {

template <class T> constexpr std::string_view vtk_type_name() {
    if constexpr (std::is_same_v<T, double>)
        return "Float64";
    else if constexpr (std::is_same_v<T, std::int64_t>)
        return "Int64";
    else {
        static_assert(std::is_same_v<T, std::uint8_t>);
        return "UInt8";
    }
}

std::string xml_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (const char c : s) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

template <class T> std::string_view bytes_of(std::span<const T> data) {
    return {reinterpret_cast<const char *>(data.data()), data.size_bytes()};
}

// Appends the base64 encoding of bytes; appending runs whose lengths are multiples of 3
// gives one continuous base64 stream.
void append_base64(std::string &out, std::string_view bytes) {
    static constexpr char alphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const std::size_t start = out.size();
    out.resize(start + (bytes.size() + 2) / 3 * 4);
    char *dst = out.data() + start;
    auto byte = [&](std::size_t k) {
        return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[k]));
    };
    std::size_t i = 0;
    for (; i + 3 <= bytes.size(); i += 3, dst += 4) {
        const std::uint32_t v = byte(i) << 16 | byte(i + 1) << 8 | byte(i + 2);
        dst[0] = alphabet[v >> 18];
        dst[1] = alphabet[(v >> 12) & 63U];
        dst[2] = alphabet[(v >> 6) & 63U];
        dst[3] = alphabet[v & 63U];
    }
    const std::size_t rest = bytes.size() - i;
    if (rest > 0) {
        const std::uint32_t v = byte(i) << 16 | (rest == 2 ? byte(i + 1) << 8 : 0U);
        dst[0] = alphabet[v >> 18];
        dst[1] = alphabet[(v >> 12) & 63U];
        dst[2] = rest == 2 ? alphabet[(v >> 6) & 63U] : '=';
        dst[3] = '=';
    }
}

// Characters of a DataArray element holding bytes, apart from its attributes.
std::size_t data_array_size(std::size_t bytes) {
    return (8 + bytes + 2) / 3 * 4 + 160;
}

// <DataArray ...>base64([UInt64 byte count][bytes])</DataArray>, with the given extra
// attributes (each starting with a space).
void append_data_array(std::string &out, std::string_view indent, std::string_view type,
                       std::string_view name, std::string_view attributes, std::string_view bytes) {
    out.append(indent).append("<DataArray type=\"").append(type);
    out.append("\" Name=\"").append(xml_escape(name)).append("\"").append(attributes);
    out.append(" format=\"binary\">");
    // The 8-byte header with the first data byte makes 9 bytes, a whole number of base64
    // quanta, so the data can be encoded in place after it as one stream.
    const std::uint64_t n = bytes.size();
    std::array<char, sizeof n + 1> head{};
    std::memcpy(head.data(), &n, sizeof n);
    const std::size_t lead = bytes.empty() ? 0 : 1;
    if (lead > 0)
        head[sizeof n] = bytes[0];
    append_base64(out, std::string_view(head.data(), sizeof n + lead));
    append_base64(out, bytes.substr(lead));
    out.append("</DataArray>\n");
}

void check_indices(std::span<const std::int64_t> indices, std::size_t n_points,
                   std::string_view what) {
    for (const std::int64_t k : indices)
        if (k < 0 || static_cast<std::uint64_t>(k) >= n_points)
            throw std::logic_error("VtpBuilder: " + std::string(what) + " refers to point " +
                                   std::to_string(k) + " of " + std::to_string(n_points));
}

} // namespace

std::string base64_encode(std::string_view bytes) {
    std::string out;
    append_base64(out, bytes);
    return out;
}

template <class T>
VtpBuilder::Array VtpBuilder::make_array(std::string name, int components,
                                         std::span<const T> data) {
    if (components < 1 || data.size() % static_cast<std::size_t>(components) != 0)
        throw std::invalid_argument("VtpBuilder: array '" + name + "' has " +
                                    std::to_string(data.size()) + " values, not a multiple of " +
                                    std::to_string(components) + " components");
    const std::size_t tuples = data.size() / static_cast<std::size_t>(components);
    return Array{std::move(name), vtk_type_name<T>(), components, tuples,
                 std::string(bytes_of(data))};
}

void VtpBuilder::set_points(std::vector<double> xyz) {
    if (xyz.size() % 3 != 0)
        throw std::invalid_argument("VtpBuilder: point coordinates are not (x, y, z) triples");
    points_ = std::move(xyz);
}

void VtpBuilder::set_verts(std::vector<std::int64_t> point_indices) {
    verts_ = std::move(point_indices);
}

void VtpBuilder::set_verts_all_points() {
    verts_.resize(point_count());
    for (std::size_t i = 0; i < verts_.size(); ++i)
        verts_[i] = static_cast<std::int64_t>(i);
}

void VtpBuilder::set_lines(std::vector<std::int64_t> point_pairs) {
    if (point_pairs.size() % 2 != 0)
        throw std::invalid_argument("VtpBuilder: line cells need point pairs");
    lines_ = std::move(point_pairs);
}

void VtpBuilder::add_point_array(std::string name, int components, std::span<const double> data) {
    point_arrays_.push_back(make_array(std::move(name), components, data));
}
void VtpBuilder::add_point_array(std::string name, int components,
                                 std::span<const std::int64_t> data) {
    point_arrays_.push_back(make_array(std::move(name), components, data));
}
void VtpBuilder::add_point_array(std::string name, int components,
                                 std::span<const std::uint8_t> data) {
    point_arrays_.push_back(make_array(std::move(name), components, data));
}
void VtpBuilder::add_cell_array(std::string name, int components, std::span<const double> data) {
    cell_arrays_.push_back(make_array(std::move(name), components, data));
}
void VtpBuilder::add_cell_array(std::string name, int components,
                                std::span<const std::int64_t> data) {
    cell_arrays_.push_back(make_array(std::move(name), components, data));
}
void VtpBuilder::add_cell_array(std::string name, int components,
                                std::span<const std::uint8_t> data) {
    cell_arrays_.push_back(make_array(std::move(name), components, data));
}
void VtpBuilder::add_field_array(std::string name, std::span<const double> data) {
    field_arrays_.push_back(make_array(std::move(name), 1, data));
}

std::string VtpBuilder::str() const {
    const std::size_t n_points = point_count();
    const std::size_t n_lines = lines_.size() / 2;
    check_indices(verts_, n_points, "a vertex cell");
    check_indices(lines_, n_points, "a line cell");
    auto check_tuples = [](const std::vector<Array> &arrays, std::size_t n, const char *kind) {
        for (const Array &a : arrays)
            if (a.tuples != n)
                throw std::logic_error("VtpBuilder: " + std::string(kind) + " array '" + a.name +
                                       "' has " + std::to_string(a.tuples) + " tuples, expected " +
                                       std::to_string(n));
    };
    check_tuples(point_arrays_, n_points, "point");
    check_tuples(cell_arrays_, cell_count(), "cell");

    auto append_arrays = [](std::string &out, const std::vector<Array> &arrays,
                            std::string_view indent, bool with_tuples) {
        for (const Array &a : arrays) {
            std::string attributes = " NumberOfComponents=\"" + std::to_string(a.components) + "\"";
            if (with_tuples)
                attributes += " NumberOfTuples=\"" + std::to_string(a.tuples) + "\"";
            append_data_array(out, indent, a.type, a.name, attributes, a.bytes);
        }
    };
    // connectivity and offsets of cells with `per_cell` points each
    auto append_cells = [](std::string &out, std::string_view tag,
                           const std::vector<std::int64_t> &connectivity, std::size_t per_cell) {
        if (connectivity.empty())
            return;
        std::vector<std::int64_t> offsets(connectivity.size() / per_cell);
        for (std::size_t c = 0; c < offsets.size(); ++c)
            offsets[c] = static_cast<std::int64_t>((c + 1) * per_cell);
        out.append("      <").append(tag).append(">\n");
        append_data_array(out, "        ", "Int64", "connectivity", "",
                          bytes_of(std::span<const std::int64_t>(connectivity)));
        append_data_array(out, "        ", "Int64", "offsets", "",
                          bytes_of(std::span<const std::int64_t>(offsets)));
        out.append("      </").append(tag).append(">\n");
    };

    std::size_t size = 1024 + data_array_size(points_.size() * sizeof(double)) +
                       2 * data_array_size((verts_.size() + lines_.size()) * sizeof(std::int64_t));
    for (const auto *arrays : {&point_arrays_, &cell_arrays_, &field_arrays_})
        for (const Array &a : *arrays)
            size += data_array_size(a.bytes.size()) + a.name.size();
    std::string out;
    out.reserve(size);
    out += "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n"
           "  <PolyData>\n";
    if (!field_arrays_.empty()) {
        out += "    <FieldData>\n";
        append_arrays(out, field_arrays_, "      ", true);
        out += "    </FieldData>\n";
    }
    out += "    <Piece NumberOfPoints=\"" + std::to_string(n_points) + "\" NumberOfVerts=\"" +
           std::to_string(verts_.size()) + "\" NumberOfLines=\"" + std::to_string(n_lines) +
           "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    out += "      <PointData>\n";
    append_arrays(out, point_arrays_, "        ", false);
    out += "      </PointData>\n      <CellData>\n";
    append_arrays(out, cell_arrays_, "        ", false);
    out += "      </CellData>\n      <Points>\n";
    append_data_array(out, "        ", "Float64", "Points", " NumberOfComponents=\"3\"",
                      bytes_of(std::span<const double>(points_)));
    out += "      </Points>\n";
    append_cells(out, "Verts", verts_, 1);
    append_cells(out, "Lines", lines_, 2);
    out += "    </Piece>\n  </PolyData>\n</VTKFile>\n";
    return out;
}

VtpBuilder particles_vtp_builder(const ParticleStore &p, double time) {
    std::vector<std::size_t> shown;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.active[i] != 0)
            shown.push_back(i);
    const std::size_t n = shown.size();
    std::vector<double> points(3 * n), velocity(3 * n), displacement(3 * n);
    std::vector<double> radius(n), speed(n), disp_mag(n), rotation(n), angular_velocity(n);
    std::vector<std::int64_t> id(n);
    std::vector<std::uint8_t> fixed(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = shown[k];
        const double dx = p.x[i] - p.x0[i];
        const double dz = p.z[i] - p.z0[i];
        points[3 * k] = p.x[i];
        points[3 * k + 2] = p.z[i];
        velocity[3 * k] = p.vx[i];
        velocity[3 * k + 2] = p.vz[i];
        displacement[3 * k] = dx;
        displacement[3 * k + 2] = dz;
        radius[k] = p.r[i];
        speed[k] = std::hypot(p.vx[i], p.vz[i]);
        disp_mag[k] = std::hypot(dx, dz);
        rotation[k] = p.theta[i];
        angular_velocity[k] = p.omega[i];
        id[k] = p.id[i];
        fixed[k] = p.fixed[i] != 0 ? 1 : 0;
    }
    VtpBuilder b;
    b.set_points(std::move(points));
    b.set_verts_all_points();
    b.add_point_array("radius", 1, radius);
    b.add_point_array("velocity", 3, velocity);
    b.add_point_array("speed", 1, speed);
    b.add_point_array("displacement", 3, displacement);
    b.add_point_array("displacement_magnitude", 1, disp_mag);
    b.add_point_array("rotation", 1, rotation);
    b.add_point_array("angular_velocity", 1, angular_velocity);
    b.add_point_array("id", 1, id);
    b.add_point_array("fixed", 1, fixed);
    const std::array<double, 1> time_value = {time};
    b.add_field_array("TimeValue", time_value);
    return b;
}

std::string particles_to_vtp(const ParticleStore &p, double time) {
    return particles_vtp_builder(p, time).str();
}

std::string pvd_collection(const std::vector<std::pair<double, std::string>> &time_and_file) {
    std::string out = "<?xml version=\"1.0\"?>\n"
                      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
                      "header_type=\"UInt64\">\n"
                      "  <Collection>\n";
    for (const auto &[time, file] : time_and_file) {
        if (!std::isfinite(time))
            throw std::invalid_argument("pvd_collection: non-finite time for '" + file + "'");
        std::array<char, 32> buf{};
        const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), time);
        out.append("    <DataSet timestep=\"").append(buf.data(), res.ptr);
        out.append("\" group=\"\" part=\"0\" file=\"").append(xml_escape(file)).append("\"/>\n");
    }
    out += "  </Collection>\n</VTKFile>\n";
    return out;
}

} // namespace mdem
