#pragma once
// A minimal owning image: contiguous rows, (u, v) = (column, row), pixel centres at integers
// (DESIGN.md, image frame: u right, v down). OpenCV types stay out of the core API so the
// algorithms can be read, tested and benchmarked without it; io/ converts at the edges.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "stereonav/core/error.hpp"

namespace stereonav {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, T fill = T{}) : width_(width), height_(height) {
    STEREONAV_CHECK(width >= 0 && height >= 0, "image size must not be negative");
    data_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return data_.empty(); }
  std::size_t size() const { return data_.size(); }

  T* row(int v) { return data_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(width_); }
  const T* row(int v) const {
    return data_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(width_);
  }
  T& operator()(int u, int v) { return row(v)[u]; }
  const T& operator()(int u, int v) const { return row(v)[u]; }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width_ && v < height_; }

  std::span<T> pixels() { return data_; }
  std::span<const T> pixels() const { return data_; }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }

  friend bool operator==(const Image&, const Image&) = default;

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<T> data_;
};

using ImageU8 = Image<std::uint8_t>;
using ImageF32 = Image<float>;
using ImageRgb8 = Image<Rgb8>;

/// Disparity image of the left (reference) view, in pixels, d >= 0; NaN = invalid (DESIGN.md).
using DisparityImage = ImageF32;
/// Depth image of the left view: z along the optical axis, metres; NaN = unknown.
using DepthImage = ImageF32;

template <typename A, typename B>
bool sameSize(const Image<A>& a, const Image<B>& b) {
  return a.width() == b.width() && a.height() == b.height();
}

}  // namespace stereonav
