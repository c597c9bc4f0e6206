#include "io/read_formats.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>

#include "error.h"

namespace meshoffset {
namespace {

// ---- text helpers ---------------------------------------------------------------------------

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

char lower(char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; }

bool iequals(std::string_view a, std::string_view b)
{
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (lower(a[i]) != lower(b[i])) return false;
    return true;
}

//! A token as the user can read it in a message: at most 20 printable characters.
std::string quoted(std::string_view tok)
{
    std::string s = "'";
    for (char c : tok.substr(0, 20)) s += (c >= 32 && c < 127) ? c : '?';
    if (tok.size() > 20) s += "...";
    return s + "'";
}

bool parse_double(std::string_view tok, double& v)
{
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (b != e && *b == '+') ++b;
    if (b == e) return false;
    const auto [p, ec] = std::from_chars(b, e, v);
    if (p != e) return false;
    if (ec == std::errc::result_out_of_range) {
        // from_chars leaves v alone on overflow and underflow; strtod says which it was.
        char buf[64];
        if (tok.size() >= sizeof buf) return false;
        std::memcpy(buf, tok.data(), tok.size());
        buf[tok.size()] = 0;
        v = std::strtod(buf, nullptr);
        return true;
    }
    return ec == std::errc();
}

bool parse_int(std::string_view tok, int64_t& v)
{
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (b != e && *b == '+') ++b;
    const auto [p, ec] = std::from_chars(b, e, v);
    return b != e && p == e && ec == std::errc();
}

//! Whitespace-separated tokens of a text, counting lines for messages.
struct Scanner {
    std::string_view s;
    size_t pos = 0;
    size_t line = 1;

    bool next(std::string_view& tok)
    {
        while (pos < s.size() && is_space(s[pos])) line += s[pos++] == '\n';
        if (pos == s.size()) return false;
        const size_t b = pos;
        while (pos < s.size() && !is_space(s[pos])) ++pos;
        tok = s.substr(b, pos - b);
        return true;
    }
    void skip_line()
    {
        while (pos < s.size() && s[pos] != '\n') ++pos;
    }
    size_t left() const { return s.size() - pos; }
};

//! Lines without their terminator ("\n" or "\r\n") and without a '#' comment when asked.
struct Lines {
    std::string_view s;
    size_t pos = 0;
    size_t line = 0;

    bool next(std::string_view& out)
    {
        if (pos >= s.size()) return false;
        size_t e = s.find('\n', pos);
        if (e == std::string_view::npos) e = s.size();
        out = s.substr(pos, e - pos);
        pos = e + 1;
        ++line;
        if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
        return true;
    }
    //! The next line that holds something once its comment is cut.
    bool next_content(std::string_view& out)
    {
        while (next(out)) {
            out = out.substr(0, out.find('#'));
            if (std::any_of(out.begin(), out.end(), [](char c) { return !is_space(c); })) return true;
        }
        return false;
    }
    size_t left() const { return pos < s.size() ? s.size() - pos : 0; }
};

// ---- the mesh under construction ------------------------------------------------------------

class Builder {
public:
    Builder(const std::string& name, int64_t index_base) : name_(name), base_(index_base) {}

    [[noreturn]] void fail(const std::string& what) const
    {
        throw InputError(ExitCode::input_corrupt, name_ + ": " + what);
    }
    [[noreturn]] void fail_at(size_t line, const std::string& what) const
    {
        fail("line " + std::to_string(line) + ": " + what);
    }

    void reserve(size_t vertices, size_t faces)
    {
        mesh_.positions.reserve(vertices);
        mesh_.triangles.reserve(faces);
    }
    size_t vertices() const { return mesh_.positions.size(); }

    void vertex(double x, double y, double z)
    {
        for (const double c : {x, y, z}) {
            if (!std::isfinite(c))
                ++nonfinite_;
            else if (std::abs(c) > kMaxCoordinate && !huge_)
                huge_ = c;
        }
        if (mesh_.positions.size() >= kNone) fail("more than 4294967294 vertices are not supported");
        mesh_.positions.emplace_back(x, y, z);
    }

    //! A corner of the polygon being read, as a 0-based index (checked in finish()).
    void corner(int64_t index) { loop_.push_back(index); }

    void end_polygon()
    {
        for (const int64_t i : loop_)
            if (i < 0 || i >= int64_t(kNone)) bad_index(i);
        for (size_t i = 1; i + 1 < loop_.size(); ++i)
            mesh_.triangles.push_back({uint32_t(loop_[0]), uint32_t(loop_[i]), uint32_t(loop_[i + 1])});
        loop_.clear();
    }

    Mesh finish()
    {
        if (nonfinite_)
            throw InputError(ExitCode::input_nonfinite,
                             name_ + " has " + std::to_string(nonfinite_) + " NaN or Inf coordinates");
        if (huge_) {
            char v[32];
            std::snprintf(v, sizeof v, "%g", *huge_);
            throw InputError(ExitCode::input_nonfinite, name_ + ": coordinates beyond 1e150 are not supported (found " +
                                                            v + ")");
        }
        if (mesh_.triangles.empty()) fail("no triangles");
        const uint32_t n = uint32_t(mesh_.positions.size());
        for (const auto& t : mesh_.triangles)
            for (const uint32_t v : t)
                if (v >= n) bad_index(v);
        return std::move(mesh_);
    }

private:
    [[noreturn]] void bad_index(int64_t i) const
    {
        fail("a face refers to vertex " + std::to_string(i + base_) + ", the file has " +
             std::to_string(mesh_.positions.size()) + " vertices");
    }

    const std::string& name_;
    int64_t base_; // how the file counts vertices, for messages: 0, or 1 for OBJ
    Mesh mesh_;
    std::vector<int64_t> loop_;
    size_t nonfinite_ = 0;
    std::optional<double> huge_;
};

// ---- STL ------------------------------------------------------------------------------------

float le_float(const char* p)
{
    uint32_t u;
    std::memcpy(&u, p, 4);
    if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

uint32_t le_u32(const char* p)
{
    uint32_t u;
    std::memcpy(&u, p, 4);
    if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
    return u;
}

Mesh read_binary_stl(std::string_view bytes, Builder& b)
{
    if (bytes.size() < 84) b.fail("shorter than the 84-byte header of a binary STL, and not ASCII STL");
    const uint64_t claimed = le_u32(bytes.data() + 80);
    const uint64_t holds = (bytes.size() - 84) / 50;
    if (holds < claimed)
        b.fail("header says " + std::to_string(claimed) + " triangles, the file holds " + std::to_string(holds) +
               " (truncated)");
    b.reserve(3 * claimed, claimed);
    for (uint64_t t = 0; t < claimed; ++t) {
        const char* p = bytes.data() + 84 + 50 * t + 12; // after the facet normal
        for (int k = 0; k < 3; ++k, p += 12) {
            b.corner(int64_t(b.vertices()));
            b.vertex(le_float(p), le_float(p + 4), le_float(p + 8));
        }
        b.end_polygon();
    }
    return b.finish();
}

Mesh read_ascii_stl(std::string_view bytes, Builder& b)
{
    Scanner sc{bytes};
    std::string_view tok;
    bool in_facet = false;
    size_t facet_line = 0;
    auto number = [&](const char* what) {
        std::string_view t;
        double v;
        if (!sc.next(t) || !parse_double(t, v))
            b.fail_at(sc.line, std::string(what) + " needs three numbers" + (t.empty() ? "" : ", found " + quoted(t)));
        return v;
    };
    while (sc.next(tok)) {
        if (iequals(tok, "solid") || iequals(tok, "endsolid")) {
            sc.skip_line(); // the solid's name may hold spaces
        } else if (iequals(tok, "facet")) {
            if (in_facet) b.fail_at(sc.line, "'facet' inside a facet");
            in_facet = true;
            facet_line = sc.line;
            std::string_view n;
            if (!sc.next(n) || !iequals(n, "normal")) b.fail_at(sc.line, "'facet' without 'normal'");
            for (int k = 0; k < 3; ++k) number("a facet normal"); // the normal is recomputed anyway
        } else if (iequals(tok, "outer") || iequals(tok, "loop")) {
        } else if (iequals(tok, "vertex")) {
            if (!in_facet) b.fail_at(sc.line, "'vertex' outside a facet");
            const double x = number("a vertex"), y = number("a vertex"), z = number("a vertex");
            b.corner(int64_t(b.vertices()));
            b.vertex(x, y, z);
        } else if (iequals(tok, "endloop")) {
            b.end_polygon();
        } else if (iequals(tok, "endfacet")) {
            in_facet = false;
        } else {
            b.fail_at(sc.line, "unexpected " + quoted(tok) + " in ASCII STL");
        }
    }
    if (in_facet) b.fail("the file ends inside the facet that begins on line " + std::to_string(facet_line) + " (truncated)");
    return b.finish();
}

Mesh read_stl(std::string_view bytes, Builder& b)
{
    // The size rule comes first: many binary STLs begin their header with "solid".
    if (bytes.size() >= 84 && bytes.size() == 84 + 50 * uint64_t(le_u32(bytes.data() + 80)))
        return read_binary_stl(bytes, b);
    size_t i = 0;
    while (i < bytes.size() && is_space(bytes[i])) ++i;
    const bool says_solid = iequals(bytes.substr(i, 5), "solid");
    const std::string_view head = bytes.substr(0, 4096);
    const bool text = std::none_of(head.begin(), head.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u < 9 || (u > 13 && u < 32);
    });
    return says_solid && text ? read_ascii_stl(bytes, b) : read_binary_stl(bytes, b);
}

// ---- OBJ ------------------------------------------------------------------------------------

Mesh read_obj(std::string_view bytes, Builder& b)
{
    Lines lines{bytes};
    std::string_view line;
    std::string joined; // a line continued with a trailing backslash
    while (lines.next(line)) {
        const size_t at = lines.line;
        while (!line.empty() && line.back() == '\\') {
            joined.assign(line.substr(0, line.size() - 1));
            joined += ' ';
            std::string_view more;
            if (!lines.next(more)) break;
            joined += more;
            line = joined;
        }
        line = line.substr(0, line.find('#'));
        Scanner sc{line};
        std::string_view kw;
        if (!sc.next(kw)) continue;
        if (kw == "v") {
            double c[3];
            for (double& v : c) {
                std::string_view t;
                if (!sc.next(t) || !parse_double(t, v))
                    b.fail_at(at, "'v' needs three coordinates" + (t.empty() ? std::string() : ", found " + quoted(t)));
            }
            b.vertex(c[0], c[1], c[2]); // w and vertex colours are ignored
        } else if (kw == "f" || kw == "fo") {
            std::string_view t;
            while (sc.next(t)) {
                int64_t i;
                if (!parse_int(t.substr(0, t.find('/')), i)) b.fail_at(at, "bad face corner " + quoted(t));
                if (i == 0) b.fail_at(at, "face index 0 (OBJ counts vertices from 1)");
                if (i < 0) {
                    i += int64_t(b.vertices()); // relative to the vertices read so far
                    if (i < 0) b.fail_at(at, "relative face index " + quoted(t) + " reaches before the first vertex");
                } else {
                    --i; // forward references are checked once every vertex is known
                }
                b.corner(i);
            }
            b.end_polygon();
        }
        // Everything else (vt, vn, g, o, s, usemtl, mtllib, l, p, curves) carries no triangle.
    }
    return b.finish();
}

// ---- OFF ------------------------------------------------------------------------------------

Mesh read_off(std::string_view bytes, Builder& b)
{
    Lines lines{bytes};
    std::string_view line;
    if (!lines.next_content(line)) b.fail("no OFF header");
    Scanner sc{line};
    std::string_view first;
    sc.next(first);
    if (first.size() >= 3 && first.substr(first.size() - 3) == "OFF") {
        const std::string_view flags = first.substr(0, first.size() - 3);
        if (flags.find_first_not_of("STCN") != std::string_view::npos)
            b.fail("header " + quoted(first) + ": only 3-D OFF is supported");
    } else {
        sc = Scanner{line}; // the header keyword is optional; the counts open the file
    }
    int64_t counts[2];
    for (int64_t& c : counts) {
        std::string_view t;
        while (!sc.next(t)) {
            if (!lines.next_content(line)) b.fail("the file ends before the vertex and face counts (truncated)");
            sc = Scanner{line};
        }
        if (iequals(t, "BINARY")) b.fail("binary OFF is not supported");
        if (!parse_int(t, c) || c < 0)
            b.fail_at(lines.line, (t.find_first_not_of("0123456789") == std::string_view::npos ? "count " + quoted(t) + " is too large"
                                                                                              : "expected the vertex and face counts, found " + quoted(t)));
    }
    const auto [nv, nf] = counts;
    // A vertex line takes at least 6 bytes ("0 0 0\n"), a face line 8: never reserve more than fits.
    b.reserve(size_t(std::min<int64_t>(nv, lines.left() / 6)), size_t(std::min<int64_t>(nf, lines.left() / 8)));
    for (int64_t i = 0; i < nv; ++i) {
        if (!lines.next_content(line))
            b.fail("header says " + std::to_string(nv) + " vertices, the file holds " + std::to_string(i) + " (truncated)");
        Scanner v{line};
        double c[3];
        for (double& x : c) {
            std::string_view t;
            if (!v.next(t) || !parse_double(t, x))
                b.fail_at(lines.line, "a vertex needs three coordinates" + (t.empty() ? std::string() : ", found " + quoted(t)));
        }
        b.vertex(c[0], c[1], c[2]); // normals, colours and texture coordinates after them are ignored
    }
    for (int64_t f = 0; f < nf; ++f) {
        if (!lines.next_content(line))
            b.fail("header says " + std::to_string(nf) + " faces, the file holds " + std::to_string(f) + " (truncated)");
        Scanner fs{line};
        std::string_view t;
        int64_t n;
        if (!fs.next(t) || !parse_int(t, n) || n < 0) b.fail_at(lines.line, "a face must begin with its corner count");
        for (int64_t k = 0; k < n; ++k) {
            int64_t i;
            if (!fs.next(t) || !parse_int(t, i))
                b.fail_at(lines.line, "face lists " + std::to_string(n) + " corners but has " + std::to_string(k));
            b.corner(i);
        }
        b.end_polygon(); // a colour after the corners is ignored
    }
    return b.finish();
}

// ---- PLY ------------------------------------------------------------------------------------

enum class Kind { signed_int, unsigned_int, real };

struct Type {
    int size = 0; // bytes; 0 = not a type
    Kind kind = Kind::real;
};

Type ply_type(std::string_view s)
{
    if (s == "char" || s == "int8") return {1, Kind::signed_int};
    if (s == "uchar" || s == "uint8") return {1, Kind::unsigned_int};
    if (s == "short" || s == "int16") return {2, Kind::signed_int};
    if (s == "ushort" || s == "uint16") return {2, Kind::unsigned_int};
    if (s == "int" || s == "int32") return {4, Kind::signed_int};
    if (s == "uint" || s == "uint32") return {4, Kind::unsigned_int};
    if (s == "float" || s == "float32") return {4, Kind::real};
    if (s == "double" || s == "float64") return {8, Kind::real};
    return {};
}

struct Property {
    std::string name;
    Type type;       // of the value, or of the list's items
    Type count_type; // size 0 for a scalar property
};

struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
};

enum class Encoding { ascii, little, big };

//! Reads one value after another from a PLY body, in ASCII or binary.
class PlyBody {
public:
    PlyBody(std::string_view body, Encoding enc, Builder& b) : sc_{body}, enc_(enc), b_(b) {}

    size_t left() const { return sc_.left(); }
    bool ascii() const { return enc_ == Encoding::ascii; }

    //! False at the end of the data.
    bool value(Type t, double& v)
    {
        if (ascii()) {
            std::string_view tok;
            if (!sc_.next(tok)) return false;
            if (!parse_double(tok, v)) b_.fail_at(sc_.line, "expected a number, found " + quoted(tok));
            return true;
        }
        if (sc_.left() < size_t(t.size)) return false;
        unsigned char raw[8];
        std::memcpy(raw, sc_.s.data() + sc_.pos, t.size);
        sc_.pos += t.size;
        if ((enc_ == Encoding::big) != (std::endian::native == std::endian::big)) std::reverse(raw, raw + t.size);
        v = decode(raw, t);
        return true;
    }

private:
    static double decode(const unsigned char* raw, Type t)
    {
        auto get = [raw](auto x) {
            std::memcpy(&x, raw, sizeof x);
            return double(x);
        };
        switch (t.size) {
        case 1: return t.kind == Kind::signed_int ? get(int8_t()) : get(uint8_t());
        case 2: return t.kind == Kind::signed_int ? get(int16_t()) : get(uint16_t());
        case 4: return t.kind == Kind::real ? get(float()) : t.kind == Kind::signed_int ? get(int32_t()) : get(uint32_t());
        default: return get(double());
        }
    }

    Scanner sc_;
    Encoding enc_;
    Builder& b_;
};

Mesh read_ply(std::string_view bytes, Builder& b)
{
    Lines lines{bytes};
    std::string_view line;
    if (!lines.next(line) || line != "ply") b.fail("does not begin with 'ply'");
    std::optional<Encoding> enc;
    std::vector<Element> elements;
    bool ended = false;
    while (!ended && lines.next(line)) {
        Scanner sc{line};
        std::string_view kw, a, c, d, e;
        if (!sc.next(kw)) continue;
        if (kw == "format") {
            sc.next(a);
            if (a == "ascii") enc = Encoding::ascii;
            else if (a == "binary_little_endian") enc = Encoding::little;
            else if (a == "binary_big_endian") enc = Encoding::big;
            else b.fail_at(lines.line, "unknown PLY format " + quoted(a));
        } else if (kw == "element") {
            int64_t n;
            if (!sc.next(a) || !sc.next(c) || !parse_int(c, n) || n < 0)
                b.fail_at(lines.line, "an element needs a name and a count");
            elements.push_back({std::string(a), uint64_t(n), {}});
        } else if (kw == "property") {
            if (elements.empty()) b.fail_at(lines.line, "a property before any element");
            Property p;
            sc.next(a);
            if (a == "list") {
                sc.next(c);
                sc.next(d);
                sc.next(e);
                p = {std::string(e), ply_type(d), ply_type(c)};
                if (!p.count_type.size || p.count_type.kind == Kind::real || !p.type.size)
                    b.fail_at(lines.line, "bad list property types " + quoted(c) + " " + quoted(d));
            } else {
                sc.next(c);
                p = {std::string(c), ply_type(a), {}};
                if (!p.type.size) b.fail_at(lines.line, "unknown property type " + quoted(a));
            }
            elements.back().props.push_back(p);
        } else if (kw == "end_header") {
            ended = true;
        } else if (kw != "comment" && kw != "obj_info") {
            b.fail_at(lines.line, "unexpected " + quoted(kw) + " in the PLY header");
        }
    }
    if (!ended) b.fail("the header has no end_header (truncated)");
    if (!enc) b.fail("the header has no format line");

    PlyBody body(bytes.substr(std::min(lines.pos, bytes.size())), *enc, b);
    for (const Element& el : elements) {
        if (el.props.empty()) continue; // rows without properties take no bytes
        // The fewest bytes a row can take: never reserve or loop more rows than that allows.
        size_t min_row = 0;
        for (const Property& p : el.props) min_row += body.ascii() ? 2 : size_t(p.count_type.size ? p.count_type.size : p.type.size);
        const uint64_t can_hold = body.left() / min_row;
        auto truncated = [&](uint64_t got) {
            b.fail("header says " + std::to_string(el.count) + " " + el.name + " elements, the file holds " +
                   (got < el.count && got == can_hold ? "at most " : "") + std::to_string(got) + " (truncated)");
        };
        if (el.count > can_hold) truncated(can_hold);

        const bool is_vertex = el.name == "vertex";
        const bool is_face = el.name == "face";
        int xyz[3] = {-1, -1, -1};
        int corners = -1;
        for (int i = 0; i < int(el.props.size()); ++i) {
            const Property& p = el.props[size_t(i)];
            if (is_vertex && !p.count_type.size)
                for (int k = 0; k < 3; ++k)
                    if (p.name == std::string(1, char('x' + k))) xyz[k] = i;
            if (is_face && p.count_type.size && (p.name == "vertex_indices" || p.name == "vertex_index")) corners = i;
        }
        if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)) b.fail("the vertex element has no x, y and z");
        if (is_face && corners < 0) b.fail("the face element has no vertex_indices list");
        if (is_vertex) b.reserve(size_t(el.count), 0);
        if (is_face) b.reserve(0, size_t(el.count));

        for (uint64_t row = 0; row < el.count; ++row) {
            double pos[3] = {0, 0, 0};
            for (int i = 0; i < int(el.props.size()); ++i) {
                const Property& p = el.props[size_t(i)];
                double v;
                if (!p.count_type.size) {
                    if (!body.value(p.type, v)) truncated(row);
                    for (int k = 0; k < 3; ++k)
                        if (xyz[k] == i) pos[k] = v;
                    continue;
                }
                double n;
                if (!body.value(p.count_type, n)) truncated(row);
                if (n < 0 || n != std::floor(n)) b.fail("a list of " + el.name + " has length " + std::to_string(n));
                if (!body.ascii() && n * p.type.size > double(body.left())) truncated(row);
                for (double k = 0; k < n; ++k) {
                    if (!body.value(p.type, v)) truncated(row);
                    if (i == corners) {
                        if (v != std::floor(v) || v < 0 || v >= double(kNone))
                            b.fail("a face refers to vertex " + std::to_string(v));
                        b.corner(int64_t(v));
                    }
                }
                if (i == corners) b.end_polygon();
            }
            if (is_vertex) b.vertex(pos[0], pos[1], pos[2]);
        }
    }
    return b.finish();
}

} // namespace

Mesh parse_mesh(std::string_view bytes, std::string_view format, const std::string& name)
{
    Builder b(name, format == "obj" ? 1 : 0);
    if (format == "stl") return read_stl(bytes, b);
    if (format == "obj") return read_obj(bytes, b);
    if (format == "off") return read_off(bytes, b);
    if (format == "ply") return read_ply(bytes, b);
    b.fail("unknown mesh format '" + std::string(format) + "' (supported: stl obj ply off)");
}

} // namespace meshoffset
