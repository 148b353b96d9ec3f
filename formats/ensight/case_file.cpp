#include "formats/ensight/case_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "core/error.h"
#include "formats/ensight/number_field.h"

namespace granary::ensight {
namespace {

namespace fs = std::filesystem;

// Far beyond any real run, small enough that a typo ("1e9") cannot make us allocate gigabytes.
constexpr long long kMaxSteps = 10'000'000;

bool is_blank(char ch) {
    return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f';
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && is_blank(s.front())) {
        s.remove_prefix(1);
    }
    while (!s.empty() && is_blank(s.back())) {
        s.remove_suffix(1);
    }
    return s;
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& ch : out) {
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    }
    return out;
}

// Numbers are read as every EnSight parser reads them (number_field.h): a leading '+' and the
// Fortran exponents (1.0D+00, 1.0+00) included.
std::optional<long long> to_integer(std::string_view s) {
    const auto v = parse_int(s);
    return v ? std::optional<long long>(*v) : std::nullopt;
}

// Times and constants must also be finite.
std::optional<double> to_real(std::string_view s) {
    const auto v = parse_double(s);
    return v && std::isfinite(*v) ? v : std::nullopt;
}

struct Token {
    std::string text;
    // A quoted token is always a name, never a time-set or file-set number.
    bool quoted = false;
};

/// One non-blank line, comment cut off, split at its first unquoted colon.
struct Line {
    std::size_t number = 0;
    bool has_colon = false;
    /// Lower case, blank runs collapsed ("number of steps"); empty without a colon.
    std::string keyword;
    /// The words after the colon, or all words of a line without one.
    std::vector<Token> args;
};

bool has_wildcard(const std::string& pattern) {
    return pattern.find('*') != std::string::npos;
}

enum class Section { none, format, geometry, variable, time, file, skipped };

struct VariableKind {
    enum class Form { field, constant, constant_file, unsupported } form = Form::field;
    VariableShape shape = VariableShape::scalar;
    VariableLocation location = VariableLocation::node;
    bool tensor_without_symm = false;
};

std::optional<VariableKind> variable_kind(const std::string& kw) {
    using Form = VariableKind::Form;
    if (kw == "constant per case") {
        return VariableKind{Form::constant, VariableShape::scalar, VariableLocation::case_constant};
    }
    if (kw == "constant per case file") {
        return VariableKind{Form::constant_file, VariableShape::scalar,
                            VariableLocation::case_constant};
    }
    if (kw == "constant per part" || kw == "constant per part file") {
        return VariableKind{Form::unsupported};
    }
    const auto per = kw.find(" per ");
    if (per == std::string::npos) {
        return std::nullopt;
    }
    const std::string shape = kw.substr(0, per);
    const std::string where = kw.substr(per + 5);
    VariableKind k;
    if (shape == "scalar") {
        k.shape = VariableShape::scalar;
    } else if (shape == "vector") {
        k.shape = VariableShape::vector;
    } else if (shape == "tensor symm") {
        k.shape = VariableShape::tensor_symm;
    } else if (shape == "tensor asym") {
        k.shape = VariableShape::tensor_asym;
    } else if (shape == "tensor") {
        k.shape = VariableShape::tensor_symm;
        k.tensor_without_symm = true;
    } else if (shape == "complex scalar") {
        k.shape = VariableShape::complex_scalar;
    } else if (shape == "complex vector") {
        k.shape = VariableShape::complex_vector;
    } else {
        return std::nullopt;
    }
    if (where == "node") {
        k.location = VariableLocation::node;
    } else if (where == "element") {
        k.location = VariableLocation::element;
    } else if (where == "measured node") {
        k.location = VariableLocation::measured_node;
    } else {
        return std::nullopt;
    }
    const bool complex =
        k.shape == VariableShape::complex_scalar || k.shape == VariableShape::complex_vector;
    if (complex && k.location == VariableLocation::measured_node) {
        return std::nullopt;
    }
    return k;
}

/// What one `time set:` block said, kept with its lines until everything has been read (the
/// sections may come in any order, so checks wait for the end).
struct TimeSetBuild {
    TimeSet set;
    std::size_t line = 0;
    std::optional<long long> steps;
    std::size_t steps_line = 0;
    std::optional<long long> start;
    std::size_t start_line = 0;
    std::optional<long long> increment;
    std::size_t increment_line = 0;
    bool numbers_given = false;
    std::size_t numbers_line = 0;
    std::vector<long long> numbers;
    bool times_given = false;
    std::size_t times_line = 0;
};

struct FileSetBuild {
    FileSet set;
    std::size_t line = 0;
    std::vector<std::size_t> entry_lines;
    /// A `filename index:` waiting for its `number of steps:`.
    std::optional<int> pending_index;
    std::size_t pending_line = 0;
};

/// Where the numbers of a list that wraps onto the following lines go.
struct ListTarget {
    std::vector<double>* reals = nullptr;
    std::vector<long long>* integers = nullptr;
    bool non_decreasing = false;
    const char* what = "";
};

class Parser {
  public:
    Parser(std::string_view text, const fs::path& path) : text_(text), file_(path.string()) {
        c_.path = path;
    }

    CaseDefinition run();

  private:
    [[noreturn]] void fail(std::optional<std::size_t> line, const std::string& what) const {
        std::optional<std::uint64_t> at;
        if (line) {
            at = *line;
        }
        throw FormatError(file_, at, std::nullopt, what);
    }

    bool next_line(Line& out);
    void dispatch(const Line& l);
    void append_to_list(const Line& l, const std::string& file, const ListTarget& target);

    void format_line(const Line& l);
    void geometry_line(const Line& l);
    void variable_line(const Line& l);
    void time_line(const Line& l);
    void file_line(const Line& l);

    int set_number(const Token& t, std::size_t line, const char* what) const;
    long long step_count(const Line& l, const char* what) const;
    CaseFileRef positional_ref(const std::vector<Token>& toks, std::size_t count, std::size_t line,
                               const char* what) const;
    void read_number_file(const Line& l, const std::string& name, const ListTarget& target);
    TimeSetBuild& current_time_set(const Line& l);

    void finish_time_sets();
    void finish_file_sets();
    void check_ref(CaseFileRef& ref, const char* what);
    void finish_constants();

    std::string_view text_;
    std::size_t pos_ = 0;
    std::size_t line_no_ = 0;
    std::string file_;
    CaseDefinition c_;
    Section section_ = Section::none;
    std::optional<ListTarget> list_;
    std::optional<std::size_t> format_line_;
    std::optional<std::size_t> model_line_;
    std::vector<TimeSetBuild> time_sets_;
    std::vector<FileSetBuild> file_sets_;
    /// Index into c_.variables of each `constant per case` with a time set, and the line its
    /// values started on.
    std::vector<std::pair<std::size_t, std::size_t>> constants_;
};

// Splits off the comment, finds the keyword's colon and the words, honouring double quotes.
bool lex(std::string_view raw, std::size_t number, Line& out, const std::string& file) {
    bool quoted = false;
    std::optional<std::size_t> colon;
    std::size_t end = raw.size();
    for (std::size_t i = 0; i < raw.size(); ++i) {
        const char ch = raw[i];
        if (ch == '"') {
            quoted = !quoted;
        } else if (!quoted && ch == '#') {
            end = i;
            break;
        } else if (!quoted && ch == ':' && !colon) {
            colon = i;
        }
    }
    if (quoted) {
        throw FormatError(file, number, std::nullopt, "a double quote is not closed");
    }
    const std::string_view body = raw.substr(0, end);
    if (trim(body).empty()) {
        return false;
    }
    out.number = number;
    out.has_colon = colon.has_value();
    out.keyword.clear();
    std::string_view rest = body;
    if (colon) {
        const auto kw = trim(body.substr(0, *colon));
        bool gap = false;
        for (const char ch : kw) {
            if (is_blank(ch)) {
                gap = true;
                continue;
            }
            if (gap) {
                out.keyword += ' ';
                gap = false;
            }
            out.keyword += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        }
        rest = body.substr(*colon + 1);
    }
    std::size_t count = 0;
    std::size_t i = 0;
    while (i < rest.size()) {
        while (i < rest.size() && is_blank(rest[i])) {
            ++i;
        }
        if (i >= rest.size()) {
            break;
        }
        // Reuses the previous line's tokens: long number lists then cost no allocations.
        if (count == out.args.size()) {
            out.args.emplace_back();
        }
        Token& t = out.args[count++];
        t.text.clear();
        t.quoted = false;
        bool in_quotes = false;
        const std::size_t start = i;
        while (i < rest.size() && (in_quotes || !is_blank(rest[i]))) {
            if (rest[i] == '"') {
                in_quotes = !in_quotes;
                t.quoted = true;
            }
            ++i;
        }
        const std::string_view word = rest.substr(start, i - start);
        if (t.quoted) {
            for (const char ch : word) {
                if (ch != '"') {
                    t.text += ch;
                }
            }
        } else {
            t.text.assign(word);
        }
    }
    out.args.resize(count);
    return true;
}

std::optional<Section> section_of(const Line& l) {
    if (l.has_colon || l.args.size() != 1 || l.args[0].quoted) {
        return std::nullopt;
    }
    const std::string name = lower(l.args[0].text);
    if (name == "format") {
        return Section::format;
    }
    if (name == "geometry") {
        return Section::geometry;
    }
    if (name == "variable") {
        return Section::variable;
    }
    if (name == "time") {
        return Section::time;
    }
    if (name == "file") {
        return Section::file;
    }
    if (name == "material" || name == "block_continuation" || name == "scripts") {
        return Section::skipped;
    }
    return std::nullopt;
}

bool Parser::next_line(Line& out) {
    while (pos_ < text_.size()) {
        auto nl = text_.find('\n', pos_);
        if (nl == std::string_view::npos) {
            nl = text_.size();
        }
        std::string_view raw = text_.substr(pos_, nl - pos_);
        pos_ = nl + 1;
        ++line_no_;
        if (line_no_ == 1 && raw.substr(0, 3) == "\xEF\xBB\xBF") {
            raw.remove_prefix(3);  // a UTF-8 byte-order mark from Windows editors
        }
        if (lex(raw, line_no_, out, file_)) {
            return true;
        }
    }
    return false;
}

CaseDefinition Parser::run() {
    Line l;
    while (next_line(l)) {
        dispatch(l);
    }
    if (!format_line_) {
        fail(std::nullopt, "no FORMAT section with 'type: ensight' or 'type: ensight gold'");
    }
    if (!model_line_) {
        fail(std::nullopt, "no GEOMETRY section with a 'model:' line");
    }
    finish_time_sets();
    finish_file_sets();
    check_ref(c_.model, "model");
    if (c_.measured) {
        check_ref(*c_.measured, "measured");
    }
    for (auto& v : c_.variables) {
        if (v.location == VariableLocation::case_constant) {
            if (v.file.time_set && !c_.time_set(*v.file.time_set)) {
                fail(v.file.line, fmt::format("constant '{}' uses time set {}, which the TIME "
                                              "section does not define",
                                              v.name, *v.file.time_set));
            }
            continue;
        }
        check_ref(v.file, "variable");
        if (v.imaginary_file) {
            check_ref(*v.imaginary_file, "variable");
        }
    }
    finish_constants();
    return std::move(c_);
}

void Parser::dispatch(const Line& l) {
    if (const auto s = section_of(l)) {
        list_.reset();
        section_ = *s;
        if (*s == Section::skipped) {
            c_.notes.push_back(fmt::format("line {}: section {} skipped (not used by Granary)",
                                           l.number, l.args[0].text));
        }
        return;
    }
    if (section_ == Section::skipped) {
        return;
    }
    if (!l.has_colon) {
        if (list_) {
            append_to_list(l, file_, *list_);
            return;
        }
        if (section_ == Section::none) {
            fail(l.number, fmt::format("expected a section keyword (FORMAT, GEOMETRY, VARIABLE, "
                                       "TIME, FILE), found '{}'",
                                       l.args[0].text));
        }
        fail(l.number, fmt::format("unknown section or keyword '{}' (a keyword ends with ':')",
                                   l.args[0].text));
    }
    list_.reset();
    switch (section_) {
        case Section::none:
            fail(l.number,
                 fmt::format("'{}:' comes before any section; expected FORMAT first", l.keyword));
        case Section::format:
            format_line(l);
            break;
        case Section::geometry:
            geometry_line(l);
            break;
        case Section::variable:
            variable_line(l);
            break;
        case Section::time:
            time_line(l);
            break;
        case Section::file:
            file_line(l);
            break;
        case Section::skipped:
            break;
    }
}

void Parser::append_to_list(const Line& l, const std::string& file, const ListTarget& target) {
    for (const auto& t : l.args) {
        if (target.integers) {
            const auto v = to_integer(t.text);
            if (!v || t.quoted) {
                throw FormatError(file, l.number, std::nullopt,
                                  fmt::format("expected an integer in the {} list, found '{}'",
                                              target.what, t.text));
            }
            target.integers->push_back(*v);
        } else {
            const auto v = to_real(t.text);
            if (!v || t.quoted) {
                throw FormatError(file, l.number, std::nullopt,
                                  fmt::format("expected a number in the {} list, found '{}'",
                                              target.what, t.text));
            }
            if (target.non_decreasing && !target.reals->empty() && *v < target.reals->back()) {
                throw FormatError(file, l.number, std::nullopt,
                                  fmt::format("{} must not decrease, but {} follows {}",
                                              target.what, t.text, target.reals->back()));
            }
            target.reals->push_back(*v);
        }
    }
}

void Parser::format_line(const Line& l) {
    if (l.keyword != "type") {
        fail(l.number, fmt::format("unknown keyword '{}:' in FORMAT; expected 'type:'", l.keyword));
    }
    if (format_line_) {
        fail(l.number, fmt::format("a second 'type:' line (the first is line {})", *format_line_));
    }
    std::string type;
    for (const auto& t : l.args) {
        if (!type.empty()) {
            type += ' ';
        }
        type += lower(t.text);
    }
    if (type == "ensight") {
        c_.dialect = Dialect::ensight6;
    } else if (type == "ensight gold") {
        c_.dialect = Dialect::gold;
    } else if (type.find("master_server") != std::string::npos) {
        fail(l.number, fmt::format("'{}' is a server-of-server (SOS) master file, which is not "
                                   "supported; open one of the case files it lists instead",
                                   file_));
    } else {
        fail(l.number,
             fmt::format("unknown type '{}'; expected 'ensight' (EnSight 6) or 'ensight gold'",
                         type));
    }
    format_line_ = l.number;
}

int Parser::set_number(const Token& t, std::size_t line, const char* what) const {
    const auto v = t.quoted ? std::nullopt : to_integer(t.text);
    if (!v || *v < 0 || *v > std::numeric_limits<int>::max()) {
        fail(line, fmt::format("expected a {} number, found '{}'", what, t.text));
    }
    return static_cast<int>(*v);
}

// `[ts] [fs] name`: which leading words are numbers is decided by how many words there are
// (`count` of them, the last being the name), so a name that starts with digits stays a name.
CaseFileRef Parser::positional_ref(const std::vector<Token>& toks, std::size_t count,
                                   std::size_t line, const char* what) const {
    CaseFileRef ref;
    ref.line = line;
    if (count == 0) {
        fail(line, fmt::format("expected [time set] [file set] {} file name", what));
    }
    if (count > 3) {
        fail(line, fmt::format("expected [time set] [file set] {} file name, found {} words "
                               "(quote a file name that has blanks)",
                               what, count));
    }
    if (count >= 2) {
        ref.time_set = set_number(toks[0], line, "time set");
    }
    if (count == 3) {
        ref.file_set = set_number(toks[1], line, "file set");
    }
    ref.pattern = toks[count - 1].text;
    if (ref.pattern.empty()) {
        fail(line, fmt::format("the {} file name is empty", what));
    }
    return ref;
}

void Parser::geometry_line(const Line& l) {
    const auto& a = l.args;
    if (l.keyword == "model") {
        if (model_line_) {
            fail(l.number,
                 fmt::format("a second 'model:' line (the first is line {})", *model_line_));
        }
        // Options follow the file name; the first option word ends the positional words.
        std::size_t first_option = a.size();
        for (std::size_t i = 1; i < a.size(); ++i) {
            if (!a[i].quoted &&
                (a[i].text == "change_coords_only" || a[i].text == "changing_geometry_per_part")) {
                first_option = i;
                break;
            }
        }
        ModelEntry m;
        static_cast<CaseFileRef&>(m) = positional_ref(a, first_option, l.number, "model");
        for (std::size_t i = first_option; i < a.size(); ++i) {
            if (a[i].text == "change_coords_only" && !a[i].quoted) {
                m.change_coords_only = true;
                if (i + 1 < a.size() && !a[i + 1].quoted && to_integer(a[i + 1].text)) {
                    m.connectivity_step = set_number(a[i + 1], l.number, "connectivity step");
                    ++i;
                }
            } else if (a[i].text == "changing_geometry_per_part" && !a[i].quoted) {
                m.changing_geometry_per_part = true;
            } else {
                fail(l.number, fmt::format("unknown model option '{}'; expected "
                                           "change_coords_only [cstep] or "
                                           "changing_geometry_per_part",
                                           a[i].text));
            }
        }
        c_.model = std::move(m);
        model_line_ = l.number;
    } else if (l.keyword == "measured") {
        if (c_.measured) {
            fail(l.number, fmt::format("a second 'measured:' line (the first is line {})",
                                       c_.measured->line));
        }
        c_.measured = positional_ref(a, a.size(), l.number, "measured");
    } else if (l.keyword == "match" || l.keyword == "boundary" || l.keyword == "rigid_body") {
        std::string args;
        for (const auto& t : a) {
            args += " " + t.text;
        }
        c_.notes.push_back(
            fmt::format("line {}: '{}:{}' recorded but not used", l.number, l.keyword, args));
    } else {
        fail(l.number, fmt::format("unknown keyword '{}:' in GEOMETRY; expected model:, "
                                   "measured:, match:, boundary: or rigid_body:",
                                   l.keyword));
    }
}

void Parser::variable_line(const Line& l) {
    const auto kind = variable_kind(l.keyword);
    if (!kind) {
        fail(l.number, fmt::format("unknown keyword '{}:' in VARIABLE; expected e.g. 'scalar per "
                                   "node:', 'vector per measured node:', 'constant per case:'",
                                   l.keyword));
    }
    using Form = VariableKind::Form;
    const auto& a = l.args;
    if (kind->form == Form::unsupported) {
        c_.notes.push_back(
            fmt::format("line {}: '{}:' is not supported and was skipped", l.number, l.keyword));
        return;
    }
    VariableEntry v;
    v.location = kind->location;
    v.shape = kind->shape;
    v.file.line = l.number;
    if (kind->form == Form::constant) {
        // `[ts] name value(s)`: two words are a name and its value, unless the second is no
        // number (then a time set and a name whose values follow on the next lines).
        const bool with_ts = a.size() >= 3 || (a.size() == 2 && !a[0].quoted &&
                                               to_integer(a[0].text) && !to_real(a[1].text));
        if (a.size() < 2) {
            fail(l.number, "expected 'constant per case: [time set] name value(s)'");
        }
        std::size_t first_value = 1;
        if (with_ts) {
            v.file.time_set = set_number(a[0], l.number, "time set");
            v.name = a[1].text;
            first_value = 2;
        } else {
            v.name = a[0].text;
        }
        c_.variables.push_back(std::move(v));
        auto& values = c_.variables.back().constant_values;
        Line rest;
        rest.number = l.number;
        rest.args.assign(a.begin() + static_cast<std::ptrdiff_t>(first_value), a.end());
        const ListTarget target{&values, nullptr, false, "constant value"};
        append_to_list(rest, file_, target);
        if (with_ts) {
            constants_.emplace_back(c_.variables.size() - 1, l.number);
            // The vector lives in c_.variables; no variable is added before a keyword line
            // ends this list, so the pointer stays valid while it is open.
            list_ = target;
        }
        return;
    }
    if (kind->form == Form::constant_file) {
        if (a.size() != 2 && a.size() != 3) {
            fail(l.number, "expected 'constant per case file: [time set] name file'");
        }
        if (a.size() == 3) {
            v.file.time_set = set_number(a[0], l.number, "time set");
        }
        v.name = a[a.size() - 2].text;
        v.file.pattern = a.back().text;
        c_.variables.push_back(std::move(v));
        const ListTarget target{&c_.variables.back().constant_values, nullptr, false,
                                "constant value"};
        read_number_file(l, c_.variables.back().file.pattern, target);
        if (a.size() == 3) {
            constants_.emplace_back(c_.variables.size() - 1, l.number);
        }
        return;
    }
    if (kind->tensor_without_symm) {
        c_.notes.push_back(
            fmt::format("line {}: '{}:' has no 'symm' or 'asym'; read as a symmetric tensor",
                        l.number, l.keyword));
    }
    const bool complex =
        v.shape == VariableShape::complex_scalar || v.shape == VariableShape::complex_vector;
    // Words after the optional [ts] [fs]: name and file, or name, real file, imaginary file
    // and frequency.
    const std::size_t fixed = complex ? 4 : 2;
    if (a.size() < fixed || a.size() > fixed + 2) {
        fail(l.number,
             fmt::format("expected '{}: [time set] [file set] name {}', found {} words (a name "
                         "must be one word; quote names with blanks)",
                         l.keyword, complex ? "real_file imaginary_file frequency" : "file",
                         a.size()));
    }
    const std::size_t lead = a.size() - fixed;
    if (lead >= 1) {
        v.file.time_set = set_number(a[0], l.number, "time set");
    }
    if (lead == 2) {
        v.file.file_set = set_number(a[1], l.number, "file set");
    }
    v.name = a[lead].text;
    v.file.pattern = a[lead + 1].text;
    if (complex) {
        CaseFileRef im = v.file;
        im.pattern = a[lead + 2].text;
        v.imaginary_file = std::move(im);
        const auto f = a[lead + 3].quoted ? std::nullopt : to_real(a[lead + 3].text);
        if (!f) {
            fail(l.number, fmt::format("expected a frequency, found '{}'", a[lead + 3].text));
        }
        v.frequency = *f;
    }
    if (v.file.pattern.empty() || (v.imaginary_file && v.imaginary_file->pattern.empty())) {
        fail(l.number, fmt::format("variable '{}' has an empty file name", v.name));
    }
    c_.variables.push_back(std::move(v));
}

long long Parser::step_count(const Line& l, const char* what) const {
    const auto v =
        l.args.size() == 1 && !l.args[0].quoted ? to_integer(l.args[0].text) : std::nullopt;
    if (!v) {
        fail(l.number, fmt::format("expected one whole number of steps for the {}", what));
    }
    if (*v <= 0 || *v > kMaxSteps) {
        fail(l.number, fmt::format("number of steps {} is out of range (1 to {})", *v, kMaxSteps));
    }
    return *v;
}

TimeSetBuild& Parser::current_time_set(const Line& l) {
    if (time_sets_.empty()) {
        fail(l.number, fmt::format("'{}:' comes before any 'time set:' line", l.keyword));
    }
    return time_sets_.back();
}

// Reads the numbers of a `... file:` line from `name`, beside the case file.
void Parser::read_number_file(const Line& l, const std::string& name, const ListTarget& target) {
    const fs::path p = c_.path.parent_path() / name;
    std::ifstream in(p, std::ios::binary);
    std::stringstream buffer;
    if (in) {
        buffer << in.rdbuf();
    }
    if (!in) {
        fail(l.number, fmt::format("cannot read '{}' named by '{}:'", p.string(), l.keyword));
    }
    const std::string text = buffer.str();
    const std::string shown = p.string();
    std::size_t pos = 0;
    std::size_t number = 0;
    Line nl;
    while (pos < text.size()) {
        auto end = text.find('\n', pos);
        if (end == std::string::npos) {
            end = text.size();
        }
        ++number;
        if (lex(std::string_view(text).substr(pos, end - pos), number, nl, shown)) {
            if (nl.has_colon) {
                throw FormatError(shown, number, std::nullopt, "expected numbers only");
            }
            append_to_list(nl, shown, target);
        }
        pos = end + 1;
    }
}

void Parser::time_line(const Line& l) {
    const auto& a = l.args;
    const std::string& kw = l.keyword;
    if (kw == "time set") {
        if (a.empty()) {
            fail(l.number, "expected 'time set: number [description]'");
        }
        TimeSetBuild b;
        b.line = l.number;
        b.set.number = set_number(a[0], l.number, "time set");
        for (const auto& t : time_sets_) {
            if (t.set.number == b.set.number) {
                fail(l.number, fmt::format("time set {} is defined twice (first at line {})",
                                           b.set.number, t.line));
            }
        }
        for (std::size_t i = 1; i < a.size(); ++i) {
            b.set.description += (i > 1 ? " " : "") + a[i].text;
        }
        time_sets_.push_back(std::move(b));
        return;
    }
    if (kw == "maximum time steps") {
        c_.notes.push_back(
            fmt::format("line {}: non-standard 'maximum time steps:' ignored", l.number));
        return;
    }
    if (time_sets_.empty() && kw == "number of steps") {
        // Some old writers leave out `time set:` when there is only one.
        TimeSetBuild b;
        b.line = l.number;
        time_sets_.push_back(std::move(b));
        c_.notes.push_back(
            fmt::format("line {}: TIME has no 'time set:' line; taken as time set 1", l.number));
    }
    TimeSetBuild& b = current_time_set(l);
    const auto twice = [&](bool given, std::size_t first) {
        if (given) {
            fail(l.number, fmt::format("'{}:' given twice for time set {} (first at line {})", kw,
                                       b.set.number, first));
        }
    };
    const auto one_integer = [&]() {
        const auto v =
            a.size() == 1 && !a[0].quoted ? to_integer(a[0].text) : std::optional<long long>{};
        if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
            fail(l.number, fmt::format("expected one integer after '{}:'", kw));
        }
        return *v;
    };
    const auto one_name = [&]() -> const std::string& {
        if (a.size() != 1) {
            fail(l.number, fmt::format("expected one file name after '{}:'", kw));
        }
        return a[0].text;
    };
    if (kw == "number of steps") {
        twice(b.steps.has_value(), b.steps_line);
        b.steps = step_count(l, "time set");
        b.steps_line = l.number;
    } else if (kw == "filename start number") {
        twice(b.start.has_value(), b.start_line);
        b.start = one_integer();
        b.start_line = l.number;
    } else if (kw == "filename increment") {
        twice(b.increment.has_value(), b.increment_line);
        b.increment = one_integer();
        b.increment_line = l.number;
    } else if (kw == "filename numbers" || kw == "filename numbers file") {
        twice(b.numbers_given, b.numbers_line);
        b.numbers_given = true;
        b.numbers_line = l.number;
        const ListTarget target{nullptr, &b.numbers, false, "filename numbers"};
        if (kw == "filename numbers file") {
            read_number_file(l, one_name(), target);
        } else {
            append_to_list(l, file_, target);
            list_ = target;  // b stays in place: no time set is added while the list is open
        }
    } else if (kw == "time values" || kw == "time values file") {
        twice(b.times_given, b.times_line);
        b.times_given = true;
        b.times_line = l.number;
        const ListTarget target{&b.set.times, nullptr, true, "time values"};
        if (kw == "time values file") {
            read_number_file(l, one_name(), target);
        } else {
            append_to_list(l, file_, target);
            list_ = target;
        }
    } else {
        fail(l.number, fmt::format("unknown keyword '{}:' in TIME; expected time set:, number "
                                   "of steps:, filename start number:, filename increment:, "
                                   "filename numbers:, time values: (or their 'file' forms)",
                                   kw));
    }
}

void Parser::file_line(const Line& l) {
    const auto& a = l.args;
    if (l.keyword == "file set") {
        if (a.size() != 1) {
            fail(l.number, "expected 'file set: number'");
        }
        FileSetBuild b;
        b.line = l.number;
        b.set.number = set_number(a[0], l.number, "file set");
        for (const auto& f : file_sets_) {
            if (f.set.number == b.set.number) {
                fail(l.number, fmt::format("file set {} is defined twice (first at line {})",
                                           b.set.number, f.line));
            }
        }
        file_sets_.push_back(std::move(b));
        return;
    }
    if (file_sets_.empty()) {
        fail(l.number, fmt::format("'{}:' comes before any 'file set:' line", l.keyword));
    }
    FileSetBuild& b = file_sets_.back();
    if (l.keyword == "filename index") {
        if (b.pending_index) {
            fail(l.number, fmt::format("'filename index:' at line {} has no 'number of steps:'",
                                       b.pending_line));
        }
        if (a.size() != 1) {
            fail(l.number, "expected 'filename index: number'");
        }
        b.pending_index = set_number(a[0], l.number, "filename index");
        b.pending_line = l.number;
    } else if (l.keyword == "number of steps") {
        FileSet::Entry e;
        e.steps = static_cast<int>(step_count(l, "file set"));
        e.filename_index = b.pending_index;
        const bool indexed = !b.set.entries.empty() && b.set.entries.front().filename_index;
        if (!b.set.entries.empty() && (!indexed || !e.filename_index)) {
            fail(l.number, fmt::format("file set {} has a second 'number of steps:'; several "
                                       "files need a 'filename index:' before each",
                                       b.set.number));
        }
        b.pending_index.reset();
        b.set.entries.push_back(e);
        b.entry_lines.push_back(l.number);
    } else {
        fail(l.number, fmt::format("unknown keyword '{}:' in FILE; expected file set:, filename "
                                   "index: or number of steps:",
                                   l.keyword));
    }
}

void Parser::finish_time_sets() {
    for (auto& b : time_sets_) {
        TimeSet& t = b.set;
        if (!b.steps) {
            fail(b.line, fmt::format("time set {} has no 'number of steps:'", t.number));
        }
        const auto steps = static_cast<std::size_t>(*b.steps);
        if (!b.times_given) {
            fail(b.line, fmt::format("time set {} has no 'time values:'", t.number));
        }
        if (t.times.size() < steps) {
            fail(b.times_line, fmt::format("time set {} has {} steps but {} time values", t.number,
                                           steps, t.times.size()));
        }
        if (t.times.size() > steps) {
            c_.notes.push_back(
                fmt::format("line {}: time set {} lists {} time values for {} "
                            "steps; the extra ones are ignored",
                            b.times_line, t.number, t.times.size(), steps));
            t.times.resize(steps);
        }
        if (b.numbers_given) {
            if (b.start || b.increment) {
                fail(b.numbers_line,
                     fmt::format("time set {} gives both 'filename numbers' and 'filename start "
                                 "number'/'filename increment'",
                                 t.number));
            }
            if (b.numbers.size() < steps) {
                fail(b.numbers_line, fmt::format("time set {} has {} steps but {} filename "
                                                 "numbers",
                                                 t.number, steps, b.numbers.size()));
            }
            if (b.numbers.size() > steps) {
                c_.notes.push_back(
                    fmt::format("line {}: time set {} lists {} filename numbers "
                                "for {} steps; the extra ones are ignored",
                                b.numbers_line, t.number, b.numbers.size(), steps));
            }
            t.file_numbers.reserve(steps);
            for (std::size_t i = 0; i < steps; ++i) {
                if (b.numbers[i] < std::numeric_limits<int>::min() ||
                    b.numbers[i] > std::numeric_limits<int>::max()) {
                    fail(b.numbers_line,
                         fmt::format("filename number {} is out of range", b.numbers[i]));
                }
                t.file_numbers.push_back(static_cast<int>(b.numbers[i]));
            }
        } else if (b.start || b.increment) {
            if (!b.start) {
                fail(b.increment_line, fmt::format("time set {} has 'filename increment:' but "
                                                   "no 'filename start number:'",
                                                   t.number));
            }
            if (!b.increment) {
                c_.notes.push_back(
                    fmt::format("line {}: time set {} has no 'filename "
                                "increment:'; taken as 1",
                                b.start_line, t.number));
            }
            const long long inc = b.increment.value_or(1);
            const long long last = *b.start + inc * static_cast<long long>(steps - 1);
            if (last < std::numeric_limits<int>::min() || last > std::numeric_limits<int>::max()) {
                fail(b.start_line, fmt::format("time set {}: the last filename number {} is out "
                                               "of range",
                                               t.number, last));
            }
            t.file_numbers.reserve(steps);
            for (std::size_t i = 0; i < steps; ++i) {
                t.file_numbers.push_back(
                    static_cast<int>(*b.start + inc * static_cast<long long>(i)));
            }
        }
        c_.time_sets.push_back(std::move(t));
    }
}

void Parser::finish_file_sets() {
    for (auto& b : file_sets_) {
        if (b.pending_index) {
            fail(b.pending_line, "'filename index:' has no 'number of steps:' after it");
        }
        if (b.set.entries.empty()) {
            fail(b.line, fmt::format("file set {} has no 'number of steps:'", b.set.number));
        }
        c_.file_sets.push_back(std::move(b.set));
    }
}

void Parser::check_ref(CaseFileRef& ref, const char* what) {
    if (has_wildcard(ref.pattern)) {
        const auto first = ref.pattern.find('*');
        const auto after = ref.pattern.find_first_not_of('*', first);
        if (after != std::string::npos && ref.pattern.find('*', after) != std::string::npos) {
            c_.notes.push_back(
                fmt::format("line {}: '{}' has several '*' runs; only the first "
                            "is replaced",
                            ref.line, ref.pattern));
        }
        if (!ref.time_set) {
            // Some codes leave the time set out; EnSight then uses time set 1.
            if (!c_.time_set(1)) {
                fail(ref.line, fmt::format("{} file '{}' has a wildcard but no time set, and "
                                           "there is no time set 1 to assume",
                                           what, ref.pattern));
            }
            ref.time_set = 1;
            c_.notes.push_back(
                fmt::format("line {}: {} file '{}' has a wildcard but no time "
                            "set; time set 1 assumed",
                            ref.line, what, ref.pattern));
        }
    }
    if (!ref.time_set) {
        return;
    }
    const TimeSet* ts = c_.time_set(*ref.time_set);
    if (!ts) {
        fail(ref.line, fmt::format("{} file '{}' uses time set {}, which the TIME section does "
                                   "not define",
                                   what, ref.pattern, *ref.time_set));
    }
    const FileSet* fset = nullptr;
    if (ref.file_set) {
        fset = c_.file_set(*ref.file_set);
        if (!fset) {
            fail(ref.line, fmt::format("{} file '{}' uses file set {}, which the FILE section "
                                       "does not define",
                                       what, ref.pattern, *ref.file_set));
        }
    }
    const bool indexed = fset && fset->entries.front().filename_index.has_value();
    if (has_wildcard(ref.pattern) && !indexed && ts->file_numbers.empty()) {
        fail(ref.line, fmt::format("{} file '{}' has a wildcard but time set {} gives no "
                                   "filename numbers (filename start number/increment or "
                                   "filename numbers)",
                                   what, ref.pattern, ts->number));
    }
}

void Parser::finish_constants() {
    for (const auto& [index, line] : constants_) {
        VariableEntry& v = c_.variables[index];
        const TimeSet* ts = c_.time_set(*v.file.time_set);
        const std::size_t steps = ts->times.size();
        if (v.constant_values.size() < steps) {
            fail(line, fmt::format("constant '{}' has {} values for the {} steps of time set {}",
                                   v.name, v.constant_values.size(), steps, ts->number));
        }
        if (v.constant_values.size() > steps) {
            c_.notes.push_back(
                fmt::format("line {}: constant '{}' has {} values for {} steps; "
                            "the extra ones are ignored",
                            line, v.name, v.constant_values.size(), steps));
            v.constant_values.resize(steps);
        }
    }
    for (const auto& v : c_.variables) {
        if (v.location == VariableLocation::case_constant && !v.file.time_set &&
            v.constant_values.size() != 1) {
            fail(v.file.line, fmt::format("constant '{}' without a time set needs exactly one "
                                          "value, found {}",
                                          v.name, v.constant_values.size()));
        }
    }
}

}  // namespace

int component_count(VariableShape shape) {
    switch (shape) {
        case VariableShape::scalar:
        case VariableShape::complex_scalar:
            return 1;
        case VariableShape::vector:
        case VariableShape::complex_vector:
            return 3;
        case VariableShape::tensor_symm:
            return 6;
        case VariableShape::tensor_asym:
            return 9;
    }
    return 1;
}

const TimeSet* CaseDefinition::time_set(int number) const {
    for (const auto& t : time_sets) {
        if (t.number == number) {
            return &t;
        }
    }
    return nullptr;
}

const FileSet* CaseDefinition::file_set(int number) const {
    for (const auto& f : file_sets) {
        if (f.number == number) {
            return &f;
        }
    }
    return nullptr;
}

CaseDefinition parse_case_text(std::string_view text, const std::filesystem::path& path) {
    return Parser(text, path).run();
}

CaseDefinition parse_case_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    // A folder opens as a stream on Linux and then reads as empty; say what it is instead.
    std::error_code ec;
    if (!in || std::filesystem::is_directory(path, ec)) {
        throw IoError(fmt::format("cannot open case file '{}'", path.string()));
    }
    std::stringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) {
        throw IoError(fmt::format("cannot read case file '{}'", path.string()));
    }
    return parse_case_text(buffer.str(), path);
}

std::filesystem::path resolve_file(const CaseDefinition& c, const CaseFileRef& ref,
                                   std::size_t index) {
    const auto folder = c.path.parent_path();
    const TimeSet* ts = nullptr;
    if (ref.time_set) {
        ts = c.time_set(*ref.time_set);
        if (!ts) {
            throw ValueError(fmt::format("'{}' names time set {}, which {} does not define",
                                         ref.pattern, *ref.time_set, c.path.string()));
        }
        if (index >= ts->times.size()) {
            throw ValueError(
                fmt::format("step {} of '{}' is out of range: time set {} has {} "
                            "steps",
                            index, ref.pattern, ts->number, ts->times.size()));
        }
    }
    const auto first = ref.pattern.find('*');
    if (first == std::string::npos) {
        return folder / ref.pattern;
    }
    if (!ts) {
        throw ValueError(fmt::format("'{}' has a wildcard but no time set", ref.pattern));
    }
    long long number = 0;
    const FileSet* fset = ref.file_set ? c.file_set(*ref.file_set) : nullptr;
    if (fset && !fset->entries.empty() && fset->entries.front().filename_index) {
        // Steps spread over several files: the wildcard takes the index of the file that
        // holds step `index`.
        std::size_t end = 0;
        bool found = false;
        for (const auto& e : fset->entries) {
            end += static_cast<std::size_t>(e.steps);
            if (index < end) {
                number = *e.filename_index;
                found = true;
                break;
            }
        }
        if (!found) {
            throw ValueError(fmt::format("step {} of '{}' lies beyond the {} steps of file set {}",
                                         index, ref.pattern, end, fset->number));
        }
    } else {
        if (index >= ts->file_numbers.size()) {
            throw ValueError(
                fmt::format("'{}' has a wildcard but time set {} gives no filename "
                            "number for step {}",
                            ref.pattern, ts->number, index));
        }
        number = ts->file_numbers[index];
    }
    const auto after = ref.pattern.find_first_not_of('*', first);
    const auto width = (after == std::string::npos ? ref.pattern.size() : after) - first;
    std::string name = ref.pattern.substr(0, first);
    name += fmt::format("{:0{}d}", number, width);
    name += ref.pattern.substr(first + width);
    return folder / name;
}

}  // namespace granary::ensight
