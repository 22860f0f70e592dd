#include "stereonav/sim/texture.hpp"

#include <algorithm>
#include <cmath>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define STEREONAV_TEXTURE_AVX2 1
#endif

#include "stereonav/core/rng.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::sim {
namespace {

constexpr int kTableBits = 8, kTableSize = 1 << kTableBits;  // the lattice repeats every 256 features

[[maybe_unused]] double smooth(double t) { return t * t * (3.0 - 2.0 * t); }

}  // namespace

NoiseTexture::NoiseTexture(std::uint64_t seed, double feature_size, int octaves) {
  requireInRange("texture octaves", octaves, 1, kMaxOctaves);
  requireThat(feature_size > 0.0, "texture feature size", feature_size, "> 0");
  std::vector<std::uint8_t> lattice(static_cast<std::size_t>(kTableSize * kTableSize));
  for (int j = 0; j < kTableSize; ++j)
    for (int i = 0; i < kTableSize; ++i)
      lattice[static_cast<std::size_t>(j * kTableSize + i)] =
          static_cast<std::uint8_t>(std::min(255.0, std::floor(hashUnit(seed, i, j) * 256.0)));
  const auto value = [&](int i, int j) -> std::uint32_t {
    return lattice[static_cast<std::size_t>(((j & (kTableSize - 1)) << kTableBits) | (i & (kTableSize - 1)))];
  };
  auto table = std::make_shared<std::vector<std::uint32_t>>(lattice.size());
  for (int j = 0; j < kTableSize; ++j)
    for (int i = 0; i < kTableSize; ++i)
      (*table)[static_cast<std::size_t>(j * kTableSize + i)] =
          value(i, j) | value(i + 1, j) << 8 | value(i, j + 1) << 16 | value(i + 1, j + 1) << 24;
  cells_ = table->data();
  table_ = std::move(table);
  double amplitude = 1.0, scale = 1.0 / feature_size, amplitude_sum = 0.0;
  for (int o = 0; o < kMaxOctaves; ++o) {
    const auto k = static_cast<std::size_t>(o);
    scale_[k] = scale;
    feature_[k] = 1.0 / scale;
    offset_s_[k] = 37.0 * o;
    offset_t_[k] = 91.0 * o;
    if (o < octaves) {
      amplitude_[k] = amplitude;
      amplitude_sum += amplitude;
    }
    amplitude *= 0.6;
    scale *= 2.0;
  }
  for (double& a : amplitude_) a /= amplitude_sum;
}

// The octaves are the lanes of one vector where the CPU has AVX2 (one gather reads every octave's
// cell, its four corners packed); elsewhere the same arithmetic, an octave at a time.
double NoiseTexture::at(double s, double t, double finest) const {
  static_assert(kMaxOctaves == 4, "one AVX2 vector of doubles holds the octaves");
  const double inv_finest = finest > 0.0 ? 1.0 / finest : 0.0;
#if STEREONAV_TEXTURE_AVX2
  const __m256d x = _mm256_fmadd_pd(_mm256_set1_pd(s), _mm256_loadu_pd(scale_.data()), _mm256_loadu_pd(offset_s_.data()));
  const __m256d y = _mm256_fmadd_pd(_mm256_set1_pd(t), _mm256_loadu_pd(scale_.data()), _mm256_loadu_pd(offset_t_.data()));
  const __m256d fx = _mm256_floor_pd(x), fy = _mm256_floor_pd(y);
  const __m256d three = _mm256_set1_pd(3.0), two = _mm256_set1_pd(2.0);
  const __m256d ax = _mm256_sub_pd(x, fx), by = _mm256_sub_pd(y, fy);
  const __m256d a = _mm256_mul_pd(_mm256_mul_pd(ax, ax), _mm256_fnmadd_pd(two, ax, three));  // smoothstep
  const __m256d b = _mm256_mul_pd(_mm256_mul_pd(by, by), _mm256_fnmadd_pd(two, by, three));
  const __m128i mask = _mm_set1_epi32(kTableSize - 1), byte = _mm_set1_epi32(0xff);
  const __m128i i = _mm_and_si128(_mm256_cvttpd_epi32(fx), mask);  // integral already: exact
  const __m128i j = _mm_and_si128(_mm256_cvttpd_epi32(fy), mask);
  const __m128i cell = _mm_i32gather_epi32(reinterpret_cast<const int*>(cells_), _mm_or_si128(_mm_slli_epi32(j, kTableBits), i), 4);
  const __m256d unit = _mm256_set1_pd(1.0 / 255.0);
  const auto corner = [&](int shift) {
    return _mm256_mul_pd(_mm256_cvtepi32_pd(_mm_and_si128(_mm_srli_epi32(cell, shift), byte)), unit);
  };
  const __m256d v00 = corner(0), v10 = corner(8), v01 = corner(16), v11 = corner(24);
  const __m256d bottom = _mm256_fmadd_pd(a, _mm256_sub_pd(v10, v00), v00);
  const __m256d top = _mm256_fmadd_pd(a, _mm256_sub_pd(v11, v01), v01);
  const __m256d n = _mm256_fmadd_pd(b, _mm256_sub_pd(top, bottom), bottom);
  // Full weight down to 2x the finest feature, fading to nothing at the finest (an octave finer than a
  // pixel would alias); the mean (0.5) replaces what fades.
  __m256d keep = _mm256_set1_pd(1.0);
  if (finest > 0.0) {
    const __m256d fade = _mm256_mul_pd(_mm256_sub_pd(_mm256_loadu_pd(feature_.data()), _mm256_set1_pd(finest)),
                                       _mm256_set1_pd(inv_finest));
    keep = _mm256_min_pd(_mm256_max_pd(fade, _mm256_setzero_pd()), keep);
  }
  const __m256d half = _mm256_set1_pd(0.5);
  const __m256d octave = _mm256_mul_pd(_mm256_loadu_pd(amplitude_.data()), _mm256_fmadd_pd(keep, _mm256_sub_pd(n, half), half));
  const __m128d pair = _mm_add_pd(_mm256_castpd256_pd128(octave), _mm256_extractf128_pd(octave, 1));
  return _mm_cvtsd_f64(_mm_add_sd(pair, _mm_unpackhi_pd(pair, pair)));
#else
  constexpr std::int64_t kMask = kTableSize - 1;
  double sum = 0.0;
  for (std::size_t o = 0; o < kMaxOctaves; ++o) {
    const double x = s * scale_[o] + offset_s_[o], y = t * scale_[o] + offset_t_[o];
    const double fx = std::floor(x), fy = std::floor(y);
    const double a = smooth(x - fx), b = smooth(y - fy);
    const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
    const std::uint32_t cell = cells_[((j & kMask) << kTableBits) | (i & kMask)];
    const auto corner = [&](int shift) { return static_cast<double>((cell >> shift) & 0xffu) * (1.0 / 255.0); };
    const double v00 = corner(0), v10 = corner(8), v01 = corner(16), v11 = corner(24);
    const double bottom = v00 + a * (v10 - v00), top = v01 + a * (v11 - v01);
    const double n = bottom + b * (top - bottom);
    const double keep = finest > 0.0 ? std::clamp((feature_[o] - finest) * inv_finest, 0.0, 1.0) : 1.0;
    sum += amplitude_[o] * (0.5 + keep * (n - 0.5));
  }
  return sum;
#endif
}

}  // namespace stereonav::sim
