// Writer and parser of the assembly CSV format (std::to_chars / std::from_chars, so the
// text is locale-independent and round-trips exactly). Owns no file writing: the text goes to
// a sink.
#include "io/assembly_csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/atomic_file.hpp"

namespace mdem {

namespace {

constexpr std::array<std::string_view, 6> column_names = {"x", "z", "r", "vx", "vz", "omega"};
constexpr std::size_t n_required = 3; // x, z, r

void append_number(std::string &out, double v) {
    std::array<char, 32> buf{};
    const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    out.append(buf.data(), res.ptr);
}

std::string number_text(double v) {
    std::string s;
    append_number(s, v);
    return s;
}

// The lines of the format, header first, into a sink through a small buffer; each disk is
// checked as it is written.
class CsvWriter {
public:
    explicit CsvWriter(ByteSink &out) : out_(out), buf_("x,z,r,vx,vz,omega\n") {}
    void add(const std::array<double, 6> &row) {
        for (std::size_t k = 0; k < row.size(); ++k) {
            if (!std::isfinite(row[k]))
                throw IoError("assembly_to_csv: disk " + std::to_string(disks_) +
                              " has a non-finite " + std::string(column_names[k]));
            if (k > 0)
                buf_.push_back(',');
            append_number(buf_, row[k]);
        }
        if (!(row[2] > 0.0))
            throw IoError("assembly_to_csv: disk " + std::to_string(disks_) +
                          " has a radius that is not positive");
        buf_.push_back('\n');
        ++disks_;
        if (buf_.size() >= std::size_t{1} << 16) {
            out_.write(buf_);
            buf_.clear();
        }
    }
    void finish() {
        out_.write(buf_);
        buf_.clear();
    }

private:
    ByteSink &out_;
    std::string buf_;
    std::size_t disks_ = 0;
};

// The disks an assembly taken from a store keeps: the active ones that are not fixed.
bool keeps(const ParticleStore &p, std::size_t i) {
    return p.fixed[i] == 0 && p.active[i] != 0;
}

// The storage indices of the disks kept, in the order of their ids (the order of the
// assembly the world was built from), whatever the storage order.
std::vector<std::size_t> kept_by_id(const ParticleStore &p) {
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (keeps(p, i))
            kept.push_back(i);
    const auto by_id = [&p](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; };
    if (!std::is_sorted(kept.begin(), kept.end(), by_id))
        std::sort(kept.begin(), kept.end(), by_id);
    return kept;
}

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t");
    if (first == std::string_view::npos)
        return {};
    const auto last = s.find_last_not_of(" \t");
    return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
    std::vector<std::string_view> fields;
    std::size_t start = 0;
    while (true) {
        const auto comma = line.find(',', start);
        fields.push_back(trim(line.substr(start, comma - start)));
        if (comma == std::string_view::npos)
            return fields;
        start = comma + 1;
    }
}

class Parser {
public:
    explicit Parser(const std::filesystem::path &path) : path_(path) {}

    [[noreturn]] void fail(std::size_t line, const std::string &problem) const {
        throw IoError(path_.string() + ":" + std::to_string(line) + ": " + problem);
    }

    // Returns the index into column_names of each header column, in file order.
    std::vector<std::size_t> parse_header(std::string_view line, std::size_t line_no) const {
        std::array<bool, column_names.size()> seen{};
        std::vector<std::size_t> columns;
        for (const std::string_view name : split_fields(line)) {
            std::size_t k = 0;
            while (k < column_names.size() && column_names[k] != name)
                ++k;
            if (k == column_names.size())
                fail(line_no, "unknown column '" + std::string(name) +
                                  "' in header (expected x,z,r and optionally vx,vz,omega)");
            if (seen[k])
                fail(line_no, "column '" + std::string(name) + "' appears twice in header");
            seen[k] = true;
            columns.push_back(k);
        }
        for (std::size_t k = 0; k < n_required; ++k)
            if (!seen[k])
                fail(line_no, "missing column '" + std::string(column_names[k]) +
                                  "' in header (x,z,r are required)");
        return columns;
    }

    double parse_number(std::string_view field, std::string_view column,
                        std::size_t line_no) const {
        const std::string what = "column '" + std::string(column) + "'";
        if (field.empty())
            fail(line_no, what + " is empty");
        std::string_view digits = field;
        if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-')
            digits.remove_prefix(1); // from_chars does not accept a leading '+'
        double v = 0.0;
        const auto res = std::from_chars(digits.data(), digits.data() + digits.size(), v);
        if (res.ec == std::errc::result_out_of_range)
            fail(line_no, what + ": '" + std::string(field) + "' is out of range of a double");
        if (res.ec != std::errc{} || res.ptr != digits.data() + digits.size())
            fail(line_no, what + ": '" + std::string(field) + "' is not a number");
        if (!std::isfinite(v))
            fail(line_no, what + ": '" + std::string(field) + "' is not finite");
        return v;
    }

    // Refuses two disks with the same centre (the contact normal between them is undefined
    // and they would stay superposed), naming the later line and the earlier one. Sorts the
    // disks by (x, z), so O(n log n); of several such pairs, the one whose later line comes
    // first is named.
    void refuse_coincident(const Assembly &a, const std::vector<std::size_t> &lines) const {
        std::vector<std::size_t> order(a.size());
        for (std::size_t i = 0; i < order.size(); ++i)
            order[i] = i;
        const auto by_centre = [&a](std::size_t i, std::size_t j) {
            if (a.x[i] != a.x[j])
                return a.x[i] < a.x[j];
            if (a.z[i] != a.z[j])
                return a.z[i] < a.z[j];
            return i < j;
        };
        std::sort(order.begin(), order.end(), by_centre);
        std::size_t first = SIZE_MAX, second = SIZE_MAX;
        for (std::size_t k = 1; k < order.size(); ++k) {
            const std::size_t i = order[k - 1], j = order[k];
            if (a.x[i] == a.x[j] && a.z[i] == a.z[j] && (second == SIZE_MAX || j < second)) {
                // i is the first of its run of equal centres only if the run starts at k - 1.
                std::size_t lead = k - 1;
                while (lead > 0 && a.x[order[lead - 1]] == a.x[j] && a.z[order[lead - 1]] == a.z[j])
                    --lead;
                first = order[lead];
                second = j;
            }
        }
        if (second != SIZE_MAX)
            fail(lines[second], "the disk has the centre of line " + std::to_string(lines[first]) +
                                    " (x = " + number_text(a.x[first]) + ", z = " +
                                    number_text(a.z[first]) + "): two disks in one place");
    }

private:
    const std::filesystem::path &path_;
};

} // namespace

std::string assembly_to_csv(const Assembly &a) {
    std::string out;
    StringSink sink(out);
    write_assembly_csv(sink, a);
    return out;
}

void write_assembly_csv(ByteSink &out, const Assembly &a) {
    const std::size_t n = a.size();
    if (a.z.size() != n || a.r.size() != n || a.vx.size() != n || a.vz.size() != n ||
        a.omega.size() != n)
        throw std::invalid_argument("assembly_to_csv: the columns of the assembly differ in "
                                    "length");
    CsvWriter csv(out);
    for (std::size_t i = 0; i < n; ++i)
        csv.add({a.x[i], a.z[i], a.r[i], a.vx[i], a.vz[i], a.omega[i]});
    csv.finish();
}

void write_assembly_csv(ByteSink &out, const ParticleStore &p) {
    CsvWriter csv(out);
    for (const std::size_t i : kept_by_id(p))
        csv.add({p.x[i], p.z[i], p.r[i], p.vx[i], p.vz[i], p.omega[i]});
    csv.finish();
}

Assembly read_assembly_csv(const std::filesystem::path &path) {
    const Parser parser(path);
    std::error_code ec;
    if (std::filesystem::is_regular_file(path, ec)) {
        const auto bytes = std::filesystem::file_size(path, ec);
        if (!ec && bytes > max_assembly_csv_bytes)
            parser.fail(0, "file is " + std::to_string(bytes) + " bytes, larger than the " +
                               std::to_string(max_assembly_csv_bytes >> 20) + " MiB limit");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in)
        parser.fail(0, "cannot open for reading: " + std::generic_category().message(errno));

    Assembly a;
    std::vector<std::size_t> lines;   // the line of each disk
    std::vector<std::size_t> columns; // empty until the header is read
    std::uintmax_t total = 0;
    std::size_t line_no = 0;
    std::string raw;
    while (std::getline(in, raw)) {
        ++line_no;
        total += raw.size() + 1;
        if (total > max_assembly_csv_bytes + 1) // not a regular file: count while reading
            parser.fail(line_no, "input is larger than the " +
                                     std::to_string(max_assembly_csv_bytes >> 20) + " MiB limit");
        std::string_view line = raw;
        if (line_no == 1 && line.starts_with("\xEF\xBB\xBF"))
            line.remove_prefix(3); // UTF-8 byte order mark
        line = trim(line.ends_with('\r') ? line.substr(0, line.size() - 1) : line);
        if (line.empty() || line.front() == '#')
            continue;
        if (columns.empty()) {
            columns = parser.parse_header(line, line_no);
            continue;
        }
        const auto fields = split_fields(line);
        if (fields.size() != columns.size())
            parser.fail(line_no, "expected " + std::to_string(columns.size()) +
                                     " fields as in the header, found " +
                                     std::to_string(fields.size()));
        std::array<double, column_names.size()> row{}; // absent optional columns stay 0
        for (std::size_t f = 0; f < fields.size(); ++f)
            row[columns[f]] = parser.parse_number(fields[f], column_names[columns[f]], line_no);
        if (!(row[2] > 0.0))
            parser.fail(line_no, "radius r must be positive, found " + number_text(row[2]));
        a.add(row[0], row[1], row[2], row[3], row[4], row[5]);
        lines.push_back(line_no);
    }
    if (in.bad())
        parser.fail(line_no, "read error: " + std::generic_category().message(errno));
    if (columns.empty())
        parser.fail(line_no, "no header line (the file is empty or holds only comments)");
    if (a.size() == 0)
        parser.fail(line_no, "no disks after the header");
    parser.refuse_coincident(a, lines);
    return a;
}

Assembly assembly_from_store(const ParticleStore &p) {
    Assembly a;
    for (const std::size_t i : kept_by_id(p))
        a.add(p.x[i], p.z[i], p.r[i], p.vx[i], p.vz[i], p.omega[i]);
    return a;
}

} // namespace mdem
