#include "filters/pathlines/csv_rows.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstring>
#include <numeric>

namespace granary::filters {
namespace {

// The widest a value can be: a float's shortest form is at most 15 characters
// ("-1.1754944e-38"), a 64-bit integer 20; each one is followed by a separator.
constexpr std::size_t kFloatChars = 16;
constexpr std::size_t kIdChars = 21;

// The last value formatted in one column: attributes such as a particle's radius or material
// repeat along its line, and copying their text is far cheaper than formatting them again.
struct ColumnMemo {
    std::uint32_t bits = 0;
    std::uint8_t length = 0;
    bool valid = false;
    std::array<char, kFloatChars> text{};
};

char* put_float(char* p, float value, ColumnMemo& memo) {
    const auto bits = std::bit_cast<std::uint32_t>(value);
    if (memo.valid && memo.bits == bits) {
        std::memcpy(p, memo.text.data(), kFloatChars);
        return p + memo.length;
    }
    *p = ',';
    char* end = std::to_chars(p + 1, p + kFloatChars, value).ptr;
    memo.bits = bits;
    memo.length = static_cast<std::uint8_t>(end - p);
    memo.valid = true;
    std::memcpy(memo.text.data(), p, kFloatChars);
    return end;
}

}  // namespace

CsvRowBatch::CsvRowBatch(std::vector<int> components, std::size_t rows_per_piece)
    : floats_per_row_(
          3 + static_cast<std::size_t>(std::accumulate(components.begin(), components.end(), 0))),
      rows_per_piece_(rows_per_piece) {}

void CsvRowBatch::remember_step(std::size_t step, double time) {
    if (step >= step_texts_.size()) {
        step_texts_.resize(step + 1);
    }
    if (!step_texts_[step].empty()) {
        return;
    }
    std::array<char, 64> text{};
    char* p = std::to_chars(text.data(), text.data() + 24, step).ptr;
    *p++ = ',';
    p = std::to_chars(p, text.data() + text.size(), time).ptr;
    step_texts_[step].assign(text.data(), p);
    longest_step_text_ = std::max(longest_step_text_, step_texts_[step].size());
}

void CsvRowBatch::add(const Pathline& line) {
    const std::size_t n = line.steps.size();
    for (std::size_t k = 0; k < n; ++k) {
        remember_step(line.steps[k], line.times[k]);
        ids_.push_back(line.id);
        steps_.push_back(static_cast<std::uint32_t>(line.steps[k]));
        floats_.insert(floats_.end(), line.xyz.begin() + 3 * k, line.xyz.begin() + 3 * k + 3);
        for (const auto& values : line.values) {
            const std::size_t nc = values.size() / n;
            floats_.insert(floats_.end(), values.begin() + nc * k, values.begin() + nc * (k + 1));
        }
    }
}

void CsvRowBatch::format_rows(std::size_t first, std::size_t end, std::string& out) const {
    const std::size_t widest = kIdChars + longest_step_text_ + 1 + floats_per_row_ * kFloatChars;
    // Room for every row at its widest plus the last memo copy's slack; trimmed below.
    out.resize((end - first) * widest + kFloatChars);
    std::vector<ColumnMemo> memos(floats_per_row_);
    char* p = out.data();
    for (std::size_t r = first; r < end; ++r) {
        p = std::to_chars(p, p + kIdChars, ids_[r]).ptr;
        *p++ = ',';
        const std::string& step = step_texts_[steps_[r]];
        p = std::copy(step.begin(), step.end(), p);
        const float* values = floats_.data() + r * floats_per_row_;
        // The first value follows "time" with its own separator, like the others.
        for (std::size_t c = 0; c < floats_per_row_; ++c) {
            p = put_float(p, values[c], memos[c]);
        }
        *p++ = '\n';
    }
    out.resize(static_cast<std::size_t>(p - out.data()));
}

void CsvRowBatch::format(std::vector<std::string>& pieces) {
    const std::size_t count = (rows() + rows_per_piece_ - 1) / rows_per_piece_;
    pieces.resize(count);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t i = range.begin(); i != range.end(); ++i) {
                const std::size_t first = i * rows_per_piece_;
                format_rows(first, std::min(rows(), first + rows_per_piece_), pieces[i]);
            }
        },
        tbb::simple_partitioner());
    ids_.clear();
    steps_.clear();
    floats_.clear();
}

}  // namespace granary::filters
