#pragma once
// The rows of a CSV of pathlines, formatted in parallel: lines are copied into a batch of rows
// (their views do not outlive the sink's call), and a full batch is cut into pieces of
// consecutive rows, each formatted by its own task into its own text, handed back in row order.
// Numbers are written in their shortest form that reads back to the same value (std::to_chars),
// so a file read back gives exactly the stored floats and doubles.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "filters/pathlines/pathlines.h"

namespace granary::filters {

class CsvRowBatch {
  public:
    /// Rows with x, y, z and then attributes of these components; `rows_per_piece` > 0.
    CsvRowBatch(std::vector<int> components, std::size_t rows_per_piece);

    /// Copies the samples of `line` as rows.
    void add(const Pathline& line);
    [[nodiscard]] std::size_t rows() const { return ids_.size(); }

    /// Formats every row, in order, into `pieces` (resized; its strings' memory is reused) and
    /// empties the batch.
    void format(std::vector<std::string>& pieces);

  private:
    void format_rows(std::size_t first, std::size_t end, std::string& out) const;
    void remember_step(std::size_t step, double time);

    std::size_t floats_per_row_;
    std::size_t rows_per_piece_;
    std::vector<std::uint64_t> ids_;
    std::vector<std::uint32_t> steps_;
    std::vector<float> floats_;  // rows x floats_per_row_: x y z, then the attributes
    // "step,time," per step number: a step's time is the same in every row, so it is
    // formatted once. Built in add() (one thread), read by the formatting tasks.
    std::vector<std::string> step_texts_;
    std::size_t longest_step_text_ = 0;
};

}  // namespace granary::filters
