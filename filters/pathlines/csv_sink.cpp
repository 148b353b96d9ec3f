#include "filters/pathlines/csv_sink.h"

#include <fmt/format.h>

namespace granary::filters {
namespace {

// Rows formatted per batch and per task: a batch of 64 Ki rows holds a few MB of samples and of
// text, and its 32 pieces keep every core busy.
constexpr std::size_t kBatchRows = std::size_t{1} << 16;
constexpr std::size_t kRowsPerPiece = 2048;

}  // namespace

CsvPathlineSink::CsvPathlineSink(const std::filesystem::path& path)
    : file_(path, "partial", std::size_t{1} << 20) {}

void CsvPathlineSink::begin(const std::vector<std::string>& attributes,
                            const std::vector<int>& components) {
    batch_.emplace(components, kRowsPerPiece);
    std::string header = "id,step,time,x,y,z";
    for (std::size_t a = 0; a < attributes.size(); ++a) {
        if (components[a] == 1) {
            header += "," + attributes[a];
            continue;
        }
        for (int c = 0; c < components[a]; ++c) {
            header += fmt::format(",{}_{}", attributes[a], c);
        }
    }
    header += "\n";
    file_.write(header);
}

void CsvPathlineSink::line(const Pathline& line) {
    batch_->add(line);
    if (batch_->rows() >= kBatchRows) {
        write_batch();
    }
}

void CsvPathlineSink::write_batch() {
    batch_->format(pieces_);
    for (const auto& piece : pieces_) {
        file_.write(piece);
    }
    // The disk starts on each batch while the next is formatted, so commit() waits less.
    file_.start_writeback();
}

void CsvPathlineSink::finish() {
    write_batch();
    file_.commit();
}

}  // namespace granary::filters
