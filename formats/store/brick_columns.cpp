#include "formats/store/brick_columns.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"

namespace granary::store {

BrickColumns::BrickColumns(const ChunkReader& chunk, const std::vector<AttributeInfo>& attributes,
                           std::uint32_t brick, std::size_t rows)
    : chunk_(chunk),
      attributes_(attributes),
      brick_(brick),
      rows_(rows),
      columns_(attributes.size()) {}

const BlockEntry& BrickColumns::block(std::size_t a, std::uint32_t step) const {
    const auto& name = attributes_[a].name;
    const auto* e = chunk_.find({BlockKind::column, step, brick_, name});
    if (e == nullptr) {
        throw FormatError(chunk_.path().string(), std::nullopt, std::nullopt,
                          fmt::format("no block of column '{}' for brick {} at step {} of the "
                                      "chunk",
                                      name, brick_, step));
    }
    const std::size_t values = rows_ * static_cast<std::size_t>(attributes_[a].components);
    if (e->type != ValueType::float32 || e->raw_size != values * sizeof(float)) {
        throw FormatError(chunk_.path().string(), std::nullopt, e->offset,
                          fmt::format("column '{}' brick {}: {} bytes, expected {}", name, brick_,
                                      e->raw_size, values * sizeof(float)));
    }
    return *e;
}

std::span<const float> BrickColumns::at(std::size_t a, std::uint32_t step) {
    if (a >= columns_.size()) {
        throw ValueError(fmt::format("attribute {} of {}", a, columns_.size()));
    }
    auto& c = columns_[a];
    if (c.step > static_cast<std::int64_t>(step)) {
        c.step = -1;  // backwards: start again from the chunk's first step
    }
    while (c.step < static_cast<std::int64_t>(step)) {
        advance(a);
    }
    return c.now;
}

void BrickColumns::release() {
    for (auto& c : columns_) {
        c = Column{};
    }
}

Prediction BrickColumns::prediction_for(std::size_t a, std::uint32_t step,
                                        const PredictedHeader& header, std::uint64_t offset) {
    Prediction p;
    p.predictor = header.predictor;
    if (header.predictor == Predictor::none) {
        return p;
    }
    p.previous = columns_[a].now;
    if (header.predictor == Predictor::trapezoid) {
        const std::size_t v = header.velocity_attribute;
        if (v == a || v >= attributes_.size() || attributes_[v].components != 3 ||
            attributes_[a].components != 3) {
            throw FormatError(chunk_.path().string(), std::nullopt, offset,
                              fmt::format("column '{}' is predicted by attribute {}, which is "
                                          "not another 3-component attribute",
                                          attributes_[a].name, v));
        }
        p.velocity_now = at(v, step);
        p.velocity_before = columns_[v].before;
        p.velocity_attribute = header.velocity_attribute;
    }
    return p;
}

void BrickColumns::advance(std::size_t a) {
    auto& c = columns_[a];
    const auto step = static_cast<std::uint32_t>(c.step + 1);
    const auto& e = block(a, step);
    c.next.resize(e.raw_size / sizeof(float));
    if (!is_predicted(e.codec)) {
        chunk_.read(e, std::as_writable_bytes(std::span(c.next)));
    } else {
        const auto stored = chunk_.read_stored(e, c.stored);
        const auto header = chunk_.predicted_header_of(e, stored);
        if (c.step < 0 && header.predictor != Predictor::none) {
            throw FormatError(chunk_.path().string(), std::nullopt, e.offset,
                              fmt::format("column '{}' brick {} is predicted at the chunk's first "
                                          "step, which has no step before it",
                                          attributes_[a].name, brick_));
        }
        const Prediction p = prediction_for(a, step, header, e.offset);
        chunk_.read_predicted(e, stored, p, c.next);
    }
    std::swap(c.before, c.now);
    std::swap(c.now, c.next);
    c.step = step;
    // Only `now` and `before` are kept. The third buffer and the stored bytes go back to the
    // heap, where the next block's decode reuses them: kept, a chunk's bricks would hold three
    // decoded copies of a step and one stored, every page of them first touched (a fault each).
    c.next = {};
    c.stored = {};
}

bool has_predicted_blocks(const ChunkReader& chunk) {
    return std::any_of(chunk.entries().begin(), chunk.entries().end(),
                       [](const BlockEntry& e) { return is_predicted(e.codec); });
}

}  // namespace granary::store
