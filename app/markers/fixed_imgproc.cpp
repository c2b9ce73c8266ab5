// SPDX-License-Identifier: MIT
// Allocation-free resize, rectangle morphology, border following and sub-pixel
// corner refinement (see fixed_imgproc.hpp for the semantics of each).
#include "app/markers/fixed_imgproc.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/core/hal/intrin.hpp>

namespace fabmark::markers::fixed {
namespace {

bool is_u8(const cv::Mat& m) { return m.type() == CV_8UC1 && !m.empty(); }

// Rounds half to even, as OpenCV's saturate_cast<uchar>(float) does (cvRound).
unsigned char round_u8(double v) {
  const long r = std::lrint(v);
  return static_cast<unsigned char>(std::clamp(r, 0L, 255L));
}

// One output cell's source pixels on one axis, for a fractional area ratio. The
// cell is [i * scale, (i + 1) * scale) clipped to [0, n); a source pixel weighs its
// overlap over the clipped cell length, so a partial last cell is still a mean.
// As in OpenCV, slivers of overlap up to 1e-3 px are dropped and the weights are
// floats: the sums then round as OpenCV's do.
struct AreaSpan {
  int lo = 0, hi = 0;  // whole pixels [lo, hi)
  bool head = false;   // pixel lo - 1, partly covered
  bool tail = false;   // pixel hi, partly covered
  float w_head = 0, w_mid = 0, w_tail = 0;
};

AreaSpan area_span(int i, double scale, int n) {
  const double a = i * scale, b = a + scale;
  const double cell = std::min(scale, n - a);
  AreaSpan s;
  s.hi = std::min(static_cast<int>(std::floor(b)), n - 1);
  s.lo = std::min(static_cast<int>(std::ceil(a)), s.hi);
  s.head = s.lo - a > 1e-3;
  s.tail = b - s.hi > 1e-3;
  s.w_head = static_cast<float>((s.lo - a) / cell);
  s.w_mid = static_cast<float>(1.0 / cell);
  s.w_tail = static_cast<float>(std::min(std::min(b - s.hi, 1.0), cell) / cell);
  return s;
}

// The weighted sum of one axis' samples, in source order; at(k) reads pixel k.
template <typename At>
float area_sum(const AreaSpan& s, At at) {
  float sum = 0;
  if (s.head) sum += at(s.lo - 1) * s.w_head;
  for (int k = s.lo; k < s.hi; ++k) sum += at(k) * s.w_mid;
  if (s.tail) sum += at(s.hi) * s.w_tail;
  return sum;
}

}  // namespace

// --- 1. Resizing ------------------------------------------------------------------

bool resize_area(const cv::Mat& src, cv::Mat& dst) {
  if (!is_u8(src) || !is_u8(dst) || dst.cols > src.cols || dst.rows > src.rows) return false;
  const int kx = src.cols / dst.cols, ky = src.rows / dst.rows;
  if (kx * dst.cols == src.cols && ky * dst.rows == src.rows) {
    // Integer ratio: plain block means. OpenCV's rounding: 2 x 2 blocks add 2 and
    // shift; other blocks multiply the integer sum by the float 1 / area and round
    // half to even.
    const int area = kx * ky;
    const float inv = 1.0f / static_cast<float>(area);
    // Column sums over the block's rows first (contiguous adds), then groups of
    // kx of them, a chunk of source columns at a time on the stack.
    constexpr int kChunk = 1024;
    std::array<int, kChunk> colsum;
    const int per_chunk = std::max(1, kChunk / kx);  // output pixels per chunk
    for (int y = 0; y < dst.rows; ++y) {
      auto* out = dst.ptr<unsigned char>(y);
      for (int x0 = 0; x0 < dst.cols; x0 += per_chunk) {
        const int nx = std::min(per_chunk, dst.cols - x0), ns = nx * kx;
        if (ns > kChunk) {  // a single block wider than the chunk: direct sums
          int sum = 0;
          for (int j = 0; j < ky; ++j) {
            const auto* in = src.ptr<unsigned char>(y * ky + j) + x0 * kx;
            for (int i = 0; i < kx; ++i) sum += in[i];
          }
          out[x0] = round_u8(static_cast<double>(static_cast<float>(sum) * inv));
          continue;
        }
        std::fill_n(colsum.begin(), ns, 0);
        for (int j = 0; j < ky; ++j) {
          const auto* in = src.ptr<unsigned char>(y * ky + j) + x0 * kx;
          for (int i = 0; i < ns; ++i) colsum[static_cast<std::size_t>(i)] += in[i];
        }
        for (int x = 0; x < nx; ++x) {
          int sum = 0;
          for (int i = 0; i < kx; ++i) sum += colsum[static_cast<std::size_t>(x * kx + i)];
          out[x0 + x] = kx == 2 && ky == 2 ? static_cast<unsigned char>((sum + 2) >> 2)
                                           : round_u8(static_cast<double>(static_cast<float>(sum) * inv));
        }
      }
    }
    return true;
  }
  // Fractional ratio: overlap-weighted means, rows of the cell summed in float.
  const double sx = static_cast<double>(src.cols) / dst.cols, sy = static_cast<double>(src.rows) / dst.rows;
  for (int y = 0; y < dst.rows; ++y) {
    const AreaSpan vs = area_span(y, sy, src.rows);
    auto* out = dst.ptr<unsigned char>(y);
    for (int x = 0; x < dst.cols; ++x) {
      const AreaSpan hs = area_span(x, sx, src.cols);
      const float sum = area_sum(vs, [&](int j) {
        const auto* in = src.ptr<unsigned char>(j);
        return area_sum(hs, [&](int i) { return static_cast<float>(in[i]); });
      });
      out[x] = round_u8(static_cast<double>(sum));
    }
  }
  return true;
}

bool resize_linear(const cv::Mat& src, cv::Mat& dst) {
  if (!is_u8(src) || !is_u8(dst)) return false;
  // An exact halving is a 2 x 2 mean either way; OpenCV then takes its area path.
  if (src.cols == 2 * dst.cols && src.rows == 2 * dst.rows) return resize_area(src, dst);
  // OpenCV's fixed point: 11-bit weights per axis (each rounded on its own, so a
  // pair need not add up to 2048).
  constexpr float kOne = 2048.0f;
  struct Tap {
    int i0 = 0, i1 = 0;
    int w0 = 0, w1 = 0;
  };
  const auto coordinate = [](int d, double scale) { return static_cast<float>((d + 0.5) * scale - 0.5); };
  const auto weights = [&](Tap& t, float frac) {
    t.w0 = static_cast<int>(std::lrint((1.0f - frac) * kOne));
    t.w1 = static_cast<int>(std::lrint(frac * kOne));
  };
  // Columns: outside the image the coordinate is clamped (weight all on the edge
  // pixel). Rows keep their fraction and clamp only the row index, so near the top
  // and bottom both taps read the edge row with split weights, as OpenCV does; it
  // matters because the vertical pass truncates each product separately.
  const auto column_tap = [&](int d, double scale, int n) {
    const float f = coordinate(d, scale);
    int s = static_cast<int>(std::floor(f));
    float frac = f - static_cast<float>(s);
    if (s < 0) s = 0, frac = 0;
    if (s >= n - 1) s = n - 1, frac = 0;
    Tap t;
    t.i0 = s, t.i1 = std::min(s + 1, n - 1);
    weights(t, frac);
    return t;
  };
  const auto row_tap = [&](int d, double scale, int n) {
    const float f = coordinate(d, scale);
    const int s = static_cast<int>(std::floor(f));
    Tap t;
    t.i0 = std::clamp(s, 0, n - 1), t.i1 = std::clamp(s + 1, 0, n - 1);
    weights(t, f - static_cast<float>(s));
    return t;
  };
  const double sx = 1.0 / (static_cast<double>(dst.cols) / src.cols);
  const double sy = 1.0 / (static_cast<double>(dst.rows) / src.rows);
  // Column taps for a chunk of columns at a time, on the stack: computed once per
  // chunk instead of once per pixel.
  constexpr int kChunk = 256;
  std::array<Tap, kChunk> taps;
  // Horizontal sums of the two source rows in use, kept while consecutive output
  // rows read the same rows (an upscale by k reuses each pair k times).
  std::array<std::array<int, kChunk>, 2> hsum;
  std::array<int, 2> hrow;
  for (int x0 = 0; x0 < dst.cols; x0 += kChunk) {
    const int n = std::min(kChunk, dst.cols - x0);
    for (int i = 0; i < n; ++i) taps[static_cast<std::size_t>(i)] = column_tap(x0 + i, sx, src.cols);
    hrow = {-1, -1};
    const auto horizontal = [&](int row) -> const int* {
      for (std::size_t s = 0; s < 2; ++s)
        if (hrow[s] == row) return hsum[s].data();
      return nullptr;
    };
    for (int y = 0; y < dst.rows; ++y) {
      const Tap ty = row_tap(y, sy, src.rows);
      // Fill the slot not holding the other row this output row needs.
      for (const int row : {ty.i0, ty.i1}) {
        if (horizontal(row) != nullptr) continue;
        const int other = row == ty.i0 ? ty.i1 : ty.i0;
        const std::size_t slot = hrow[0] == other ? 1 : 0;
        const auto* r = src.ptr<unsigned char>(row);
        int* h = hsum[slot].data();
        for (int i = 0; i < n; ++i) {
          const Tap& tx = taps[static_cast<std::size_t>(i)];
          h[i] = r[tx.i0] * tx.w0 + r[tx.i1] * tx.w1;
        }
        hrow[slot] = row;
      }
      const int* h0 = horizontal(ty.i0);
      const int* h1 = horizontal(ty.i1);
      auto* out = dst.ptr<unsigned char>(y) + x0;
      int i = 0;
#if CV_SIMD
      // 4-bit-reduced sums and the weights fit 16 bits: the high half of the 16-bit
      // products is exactly the (w * (h >> 4)) >> 16 above.
      const cv::v_int16 b0 = cv::vx_setall_s16(static_cast<short>(ty.w0));
      const cv::v_int16 b1 = cv::vx_setall_s16(static_cast<short>(ty.w1));
      const cv::v_int16 two = cv::vx_setall_s16(2);
      constexpr int k32 = cv::v_int32::nlanes, k16 = cv::v_int16::nlanes;
      const auto reduced = [](const int* h) {
        return cv::v_pack(cv::v_shr<4>(cv::vx_load(h)), cv::v_shr<4>(cv::vx_load(h + k32)));
      };
      const auto lanes = [&](int j) {
        return cv::v_shr<2>(cv::v_mul_hi(reduced(h0 + j), b0) + cv::v_mul_hi(reduced(h1 + j), b1) + two);
      };
      for (; i + 2 * k16 <= n; i += 2 * k16) cv::v_store(out + i, cv::v_pack_u(lanes(i), lanes(i + k16)));
#endif
      for (; i < n; ++i) {
        // The vertical pass as OpenCV rounds it: rows reduced by 4 bits, each
        // product's high 16 bits, then a rounding shift by 2.
        const int v = (((ty.w0 * (h0[i] >> 4)) >> 16) + ((ty.w1 * (h1[i] >> 4)) >> 16) + 2) >> 2;
        out[i] = static_cast<unsigned char>(std::clamp(v, 0, 255));
      }
    }
  }
  return true;
}

// --- 2. Morphology ------------------------------------------------------------------

namespace {
// Row-wide max / min, vectorised with OpenCV's universal intrinsics where the
// build has them (SSE2 / NEON baseline): the whole point of running the 1-D
// passes along rows.
struct MaxOp {
  static unsigned char one(unsigned char a, unsigned char b) { return std::max(a, b); }
#if CV_SIMD
  static cv::v_uint8 many(const cv::v_uint8& a, const cv::v_uint8& b) { return cv::v_max(a, b); }
#endif
};
struct MinOp {
  static unsigned char one(unsigned char a, unsigned char b) { return std::min(a, b); }
#if CV_SIMD
  static cv::v_uint8 many(const cv::v_uint8& a, const cv::v_uint8& b) { return cv::v_min(a, b); }
#endif
};

template <typename Op>
void combine(const unsigned char* a, const unsigned char* b, unsigned char* out, int w) {
  int x = 0;
#if CV_SIMD
  for (const int n = cv::v_uint8::nlanes; x + n <= w; x += n)
    cv::v_store(out + x, Op::many(cv::vx_load(a + x), cv::vx_load(b + x)));
#endif
  for (; x < w; ++x) out[x] = Op::one(a[x], b[x]);
}

}  // namespace

RectMorphology::RectMorphology(int max_width, int max_height, int kernel_width, int kernel_height)
    : max_w_(std::max(1, max_width)),
      max_h_(std::max(1, max_height)),
      kw_(std::max(1, kernel_width)),
      kh_(std::max(1, kernel_height)) {
  vertical_.create(max_h_, max_w_, CV_8U);
  pre_.create(max_h_ + kh_, max_w_, CV_8U);
  suf_.create(max_h_ + kh_, max_w_, CV_8U);
  line_.resize(static_cast<std::size_t>(max_w_ + kw_));
}

bool RectMorphology::dilate(const cv::Mat& src, cv::Mat& dst) { return apply<MaxOp>(src, dst); }
bool RectMorphology::erode(const cv::Mat& src, cv::Mat& dst) { return apply<MinOp>(src, dst); }

// The running extremum of k rows, anchored at k / 2, rows replicated past the
// edges: the padded rows are cut into blocks of k, and each window [i, i + k)
// spans at most two blocks, so its value is op(suffix extremum of its first block
// from i, prefix extremum of the next block up to i + k - 1): three row
// operations per row whatever k (van Herk 1992). Every step is a whole row.
template <typename Op>
void RectMorphology::columns(const cv::Mat& src, cv::Mat& dst, int k) {
  const int w = src.cols, n = src.rows;
  if (k == 1) {
    for (int y = 0; y < n; ++y) std::copy_n(src.ptr<unsigned char>(y), w, dst.ptr<unsigned char>(y));
    return;
  }
  const int before = k / 2, len = n + k - 1;
  const auto padded = [&](int j) { return src.ptr<unsigned char>(std::clamp(j - before, 0, n - 1)); };
  for (int b = 0; b < len; b += k) {
    const int e = std::min(len, b + k);
    std::copy_n(padded(b), w, pre_.ptr<unsigned char>(b));
    for (int j = b + 1; j < e; ++j)
      combine<Op>(pre_.ptr<unsigned char>(j - 1), padded(j), pre_.ptr<unsigned char>(j), w);
    std::copy_n(padded(e - 1), w, suf_.ptr<unsigned char>(e - 1));
    for (int j = e - 2; j >= b; --j)
      combine<Op>(suf_.ptr<unsigned char>(j + 1), padded(j), suf_.ptr<unsigned char>(j), w);
  }
  for (int y = 0; y < n; ++y)
    combine<Op>(suf_.ptr<unsigned char>(y), pre_.ptr<unsigned char>(y + k - 1), dst.ptr<unsigned char>(y), w);
}

template <typename Op>
bool RectMorphology::apply(const cv::Mat& src, cv::Mat& dst) {
  if (!is_u8(src) || !is_u8(dst) || src.size() != dst.size() || src.cols > max_w_ || src.rows > max_h_) return false;
  // Separable (a rectangle's extremum is the extremum of its column extrema, and
  // replicated borders clamp x and y independently): columns into a scratch
  // image, then rows from it into dst (so dst may alias src).
  cv::Mat vertical = vertical_(cv::Rect(0, 0, src.cols, src.rows));
  columns<Op>(src, vertical, kh_);
  for (int y = 0; y < src.rows; ++y) row<Op>(vertical.ptr<unsigned char>(y), dst.ptr<unsigned char>(y), src.cols, kw_);
  return true;
}

// The running extremum of k pixels along one row, anchored at k / 2, edges
// replicated. Along a row van Herk's prefix chain is sequential; instead, windows
// of 1, 2, 4, ... pixels are built by doubling (w_2s[i] = op(w_s[i], w_s[i + s]))
// and the binary digits of k select the ones that tile [i, i + k): about log2(k)
// + popcount(k) whole-row vector operations, exact like any order of max / min.
template <typename Op>
void RectMorphology::row(const unsigned char* in, unsigned char* out, int w, int k) {
  const int before = k / 2, len = w + k - 1;
  unsigned char* p = line_.data();
  for (int i = 0; i < len; ++i) p[i] = in[std::clamp(i - before, 0, w - 1)];
  bool started = false;
  int offset = 0;  // the part of the window already in out
  for (int s = 1, valid = len; s <= k; s *= 2) {
    if ((k & s) != 0) {  // p holds windows of s pixels, valid for i < valid
      if (started)
        combine<Op>(out, p + offset, out, w);
      else
        std::copy_n(p + offset, w, out);
      started = true;
      offset += s;
    }
    if (2 * s > k) break;
    valid -= s;  // double: windows of 2s pixels, in place (reads run ahead of writes)
    combine<Op>(p, p + s, p, valid);
  }
}

// --- 3. Contours --------------------------------------------------------------------

cv::Moments contour_moments(std::span<const cv::Point> points) noexcept {
  const std::size_t n = points.size();
  if (n == 0) return {};
  // Green's theorem: each edge (x0, y0) -> (x1, y1) contributes its cross product
  // times a polynomial in the end points; integer points keep every partial sum an
  // exact integer in double, so the order of summation cannot matter.
  double a00 = 0, a10 = 0, a01 = 0, a20 = 0, a11 = 0, a02 = 0, a30 = 0, a21 = 0, a12 = 0, a03 = 0;
  double x0 = points[n - 1].x, y0 = points[n - 1].y;
  for (const cv::Point& p : points) {
    const double x1 = p.x, y1 = p.y;
    const double cross = x0 * y1 - x1 * y0;
    const double xx0 = x0 * x0, xx1 = x1 * x1, yy0 = y0 * y0, yy1 = y1 * y1;
    a00 += cross;
    a10 += cross * (x0 + x1);
    a01 += cross * (y0 + y1);
    a20 += cross * (xx0 + x0 * x1 + xx1);
    a11 += cross * (x0 * (2 * y0 + y1) + x1 * (y0 + 2 * y1));
    a02 += cross * (yy0 + y0 * y1 + yy1);
    a30 += cross * (x0 + x1) * (xx0 + xx1);
    a21 += cross * (xx0 * (3 * y0 + y1) + 2 * x0 * x1 * (y0 + y1) + xx1 * (y0 + 3 * y1));
    a12 += cross * (yy0 * (3 * x0 + x1) + 2 * y0 * y1 * (x0 + x1) + yy1 * (x0 + 3 * x1));
    a03 += cross * (y0 + y1) * (yy0 + yy1);
    x0 = x1, y0 = y1;
  }
  if (std::fabs(a00) <= FLT_EPSILON) return {};
  const double s = a00 > 0 ? 1.0 : -1.0;
  return cv::Moments(a00 * (s * 0.5), a10 * (s / 6), a01 * (s / 6), a20 * (s / 12), a11 * (s / 24), a02 * (s / 12),
                     a30 * (s / 20), a21 * (s / 60), a12 * (s / 60), a03 * (s / 20));
}

namespace {
// Freeman chain directions, counter-clockwise on screen starting at +x (y down):
// 0 right, 1 up-right, 2 up, 3 up-left, 4 left, 5 down-left, 6 down, 7 down-right.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};
}  // namespace

ContourTracer::ContourTracer(int max_width, int max_height, std::size_t max_contours, std::size_t max_points)
    : max_w_(std::max(1, max_width)), max_h_(std::max(1, max_height)) {
  labels_.resize(static_cast<std::size_t>(max_w_ + 2) * static_cast<std::size_t>(max_h_ + 2));
  // Labels are 16-bit (half the memory traffic of 32): NBD = index + 2 must fit.
  max_contours = std::min<std::size_t>(max_contours, kMaxContours);
  borders_.resize(max_contours);
  order_.resize(max_contours);
  hierarchy_.resize(max_contours);
  points_.resize(max_points);
}

std::span<const cv::Point> ContourTracer::contour(int i) const noexcept {
  return {points_.data() + offset(i), length(i)};
}
std::size_t ContourTracer::offset(int i) const noexcept {
  return borders_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])].start;
}
std::size_t ContourTracer::length(int i) const noexcept {
  return borders_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])].length;
}

// Suzuki & Abe 1985, step 3: follows the border from (x, y) (label-image
// coordinates), marking it with nbd / -nbd, and stores its CHAIN_APPROX_SIMPLE
// vertices (label coordinates; the frame shift is removed later). False when the
// point store is full.
bool ContourTracer::follow(int x, int y, bool hole, int nbd) {
  Border& b = borders_[count_];
  b.start = used_points_;
  b.length = 0;
  Label* const lab = labels_.data();
  const int s = stride_;
  const int off[8] = {1, 1 - s, -s, -1 - s, -1, -1 + s, s, 1 + s};
  const int i0 = y * s + x;
  // The follower's position also as (x, y), stepped with it: no division per point.
  int cx = x, cy = y;
  const auto push = [&] {
    if (used_points_ >= points_.size()) return false;
    points_[used_points_++] = cv::Point(cx, cy);
    ++b.length;
    return true;
  };
  // (3.1) clockwise from the background neighbour that started the border (left
  // for an outer border, right for a hole) to the first foreground pixel.
  const int start_dir = hole ? 0 : 4;
  int d = start_dir;
  int i1 = -1;
  for (int k = 0; k < 8; ++k) {
    d = (d + 7) & 7;
    if (lab[i0 + off[d]] != 0) {
      i1 = i0 + off[d];
      break;
    }
  }
  if (i1 < 0) {  // isolated pixel
    lab[i0] = static_cast<Label>(-nbd);
    return push();
  }
  // The chain is closed: the step into i0 at the end comes from i1, direction
  // d ^ 4, so the start pixel is a vertex iff the first step turns from that.
  int prev_step = d ^ 4;
  int i3 = i0, back = d;  // back: direction from i3 to the previous pixel
  for (;;) {
    // (3.3) counter-clockwise from the previous pixel to the next foreground one;
    // the right neighbour (direction 0) was examined as background iff the search
    // passed direction 0 before stopping, i.e. the step is in 1..back.
    int step = back;
    int i4 = 0;
    for (int k = 0; k < 8; ++k) {
      step = (step + 1) & 7;
      i4 = i3 + off[step];
      if (lab[i4] != 0) break;
    }
    // (3.4) mark.
    if (step >= 1 && step <= back)
      lab[i3] = static_cast<Label>(-nbd);
    else if (lab[i3] == 1)
      lab[i3] = static_cast<Label>(nbd);
    if (step != prev_step) {
      if (!push()) return false;
      prev_step = step;
    }
    // (3.5) back at the start, about to repeat the first step: done.
    if (i4 == i0 && i3 == i1) break;
    back = (step + 4) & 7;
    i3 = i4;
    cx += kDx[step], cy += kDy[step];
  }
  return true;
}

bool ContourTracer::trace(const cv::Mat& binary, cv::Point offset) {
  count_ = used_points_ = 0;
  truncated_ = false;
  if (!is_u8(binary) || binary.cols > max_w_ || binary.rows > max_h_) return false;
  const int w = binary.cols, h = binary.rows;
  stride_ = w + 2;
  Label* const lab = labels_.data();
  // Only the one-pixel frame needs clearing: the image rows overwrite the rest.
  std::fill(lab, lab + stride_, 0);
  std::fill(lab + static_cast<std::ptrdiff_t>(h + 1) * stride_, lab + static_cast<std::ptrdiff_t>(h + 2) * stride_, 0);
  for (int y = 0; y < h; ++y) {
    const auto* in = binary.ptr<unsigned char>(y);
    Label* row = lab + static_cast<std::ptrdiff_t>(y + 1) * stride_;
    row[0] = row[w + 1] = 0;
    int x = 0;
#if CV_SIMD
    // min(v, 1) maps foreground to 1, widened to 16 bits (the unsigned view of the
    // same array is allowed to alias it).
    const cv::v_uint8 one = cv::vx_setall_u8(1);
    auto* out = reinterpret_cast<std::uint16_t*>(row + 1);
    for (constexpr int n = cv::v_uint8::nlanes; x + n <= w; x += n) {
      cv::v_uint16 lo, hi;
      cv::v_expand(cv::v_min(cv::vx_load(in + x), one), lo, hi);
      cv::v_store(out + x, lo);
      cv::v_store(out + x + n / 2, hi);
    }
#endif
    for (; x < w; ++x) row[x + 1] = static_cast<Label>(in[x] != 0);
  }
  // Border sequence numbers: 1 is the frame, borders get 2, 3, ... (discovery
  // index + 2), so a label maps straight back to its border.
  for (int y = 1; y <= h && !truncated_; ++y) {
    Label* row = lab + static_cast<std::ptrdiff_t>(y) * stride_;
    // Background never changes (labels go only onto foreground pixels), so runs
    // of it can be skipped in the input, eight pixels to a word.
    const auto* in = binary.ptr<unsigned char>(y - 1);  // in[x - 1] <-> row[x]
    int lnbd = 1;
    for (int x = 1; x <= w; ++x) {
      if (in[x - 1] == 0) {
        for (std::uint64_t word = 0; x + 8 <= w + 1; x += 8) {
          std::memcpy(&word, in + x - 1, sizeof word);
          if (word != 0) break;
        }
        while (x <= w && in[x - 1] == 0) ++x;
        if (x > w) break;
      }
      // Inside a run, unvisited pixels (label 1) with foreground on both sides
      // start nothing and set no LNBD: skip them eight at a time too.
      if (row[x - 1] != 0) {
        constexpr std::uint64_t kOnes = 0x0001000100010001ull;  // four 16-bit 1s, either byte order
        for (std::uint64_t a = 0, b = 0; x + 8 <= w + 1; x += 8) {
          std::memcpy(&a, row + x, sizeof a);
          std::memcpy(&b, row + x + 4, sizeof b);
          if (a != kOnes || b != kOnes || row[x + 8] == 0) break;
        }
      }
      const int f = row[x];
      bool start = false, hole = false;
      if (f == 1 && row[x - 1] == 0) {
        start = true;  // (1a) outer border
      } else if (f >= 1 && row[x + 1] == 0) {
        start = true, hole = true;  // (1b) hole border
        // The start pixel may already lie on a border (the outer one around it):
        // that border is the last met, as step (1b) of the paper has it.
        if (f > 1) lnbd = f;
      }
      if (start) {
        if (count_ >= borders_.size()) {
          truncated_ = true;
          break;
        }
        // (2) parent by table 1: a border of the other kind than LNBD's is inside
        // it; one of the same kind shares its parent.
        // The frame (LNBD 1) counts as a hole border with no parent.
        int parent = -1;
        if (lnbd >= 2) {
          const Border& lb = borders_[static_cast<std::size_t>(lnbd - 2)];
          parent = lb.hole == hole ? lb.parent : lnbd - 2;
        }
        Border& b = borders_[count_];
        b.parent = parent;
        b.hole = hole;
        b.first_child = b.next = -1;
        const int nbd = static_cast<int>(count_) + 2;
        if (!follow(x, y, hole, nbd)) {
          used_points_ = b.start;  // drop the partial chain
          truncated_ = true;
          break;
        }
        ++count_;
      }
      // (4) the last border met on this row.
      if (row[x] != 1) lnbd = std::abs(row[x]);
    }
  }
  build_output(offset);
  return true;
}

// OpenCV links each new contour in front of its parent's children, then lists the
// tree depth first (a node, its subtree, then its next sibling).
void ContourTracer::build_output(cv::Point offset) {
  int first_root = -1;
  for (int i = 0; i < static_cast<int>(count_); ++i) {
    Border& b = borders_[static_cast<std::size_t>(i)];
    int& head = b.parent < 0 ? first_root : borders_[static_cast<std::size_t>(b.parent)].first_child;
    b.next = head;
    head = i;
  }
  // Pre-order walk without a stack: the parent links lead back up.
  std::size_t n = 0;
  for (int v = first_root; v >= 0;) {
    borders_[static_cast<std::size_t>(v)].out = static_cast<int>(n);
    order_[n++] = v;
    const Border& b = borders_[static_cast<std::size_t>(v)];
    if (b.first_child >= 0) {
      v = b.first_child;
      continue;
    }
    while (v >= 0 && borders_[static_cast<std::size_t>(v)].next < 0) v = borders_[static_cast<std::size_t>(v)].parent;
    if (v >= 0) v = borders_[static_cast<std::size_t>(v)].next;
  }
  for (std::size_t o = 0; o < n; ++o) {
    const Border& b = borders_[static_cast<std::size_t>(order_[o])];
    const auto out = [&](int i) { return i < 0 ? -1 : borders_[static_cast<std::size_t>(i)].out; };
    hierarchy_[o] = cv::Vec4i(out(b.next), -1, out(b.first_child), out(b.parent));
  }
  for (std::size_t o = 0; o < n; ++o) {
    const int next = hierarchy_[o][0];
    if (next >= 0) hierarchy_[static_cast<std::size_t>(next)][1] = static_cast<int>(o);
  }
  // Label coordinates are shifted by the one-pixel frame.
  const cv::Point shift = offset - cv::Point(1, 1);
  for (std::size_t i = 0; i < used_points_; ++i) points_[i] += shift;
}

// --- 4. Sub-pixel corners -----------------------------------------------------------

CornerRefiner::CornerRefiner(int max_half_window) : max_half_(std::max(1, max_half_window)) {
  const auto side = static_cast<std::size_t>(2 * max_half_ + 1);
  mask_.resize(side * side);
  subpix_.resize((side + 2) * (side + 2));
  wx_.resize(side);
  wy_.resize(side);
}

bool CornerRefiner::refine(const cv::Mat& image, std::span<cv::Point2f> corners, cv::Size half_window,
                           cv::Size zero_zone, const cv::TermCriteria& criteria) {
  const int hw = half_window.width, hh = half_window.height;
  if (!is_u8(image) || hw < 1 || hh < 1 || hw > max_half_ || hh > max_half_) return false;
  if (zero_zone.width * 2 + 1 >= 2 * hw + 1 || zero_zone.height * 2 + 1 >= 2 * hh + 1) return false;
  const int ww = 2 * hw + 1, wh = 2 * hh + 1;
  const int sw = ww + 2, sh = wh + 2;  // one more pixel each side for the gradients
  // Gaussian weights, separable, as float (OpenCV's mask type).
  for (int i = 0; i < ww; ++i) {
    const double t = (i - hw) / static_cast<double>(hw);
    wx_[static_cast<std::size_t>(i)] = static_cast<float>(std::exp(-t * t));
  }
  for (int i = 0; i < wh; ++i) {
    const double t = (i - hh) / static_cast<double>(hh);
    wy_[static_cast<std::size_t>(i)] = static_cast<float>(std::exp(-t * t));
  }
  for (int i = 0; i < wh; ++i)
    for (int j = 0; j < ww; ++j)
      mask_[static_cast<std::size_t>(i * ww + j)] = wx_[static_cast<std::size_t>(j)] * wy_[static_cast<std::size_t>(i)];
  if (zero_zone.width >= 0 && zero_zone.height >= 0) {
    for (int i = hh - zero_zone.height; i <= hh + zero_zone.height; ++i)
      for (int j = hw - zero_zone.width; j <= hw + zero_zone.width; ++j)
        mask_[static_cast<std::size_t>(i * ww + j)] = 0;
  }
  int max_iters = 100;
  if (criteria.type & cv::TermCriteria::COUNT) max_iters = std::clamp(criteria.maxCount, 1, 100);
  double eps = (criteria.type & cv::TermCriteria::EPS) ? std::max(criteria.epsilon, 0.0) : 0.0;
  eps *= eps;

  const int cols = image.cols, rows = image.rows;
  // Bilinear resampling of an sw x sh window centred on c (getRectSubPix: the
  // window's top-left at c - (size - 1) / 2), replicated edges outside the image.
  const auto resample = [&](cv::Point2f c) {
    const float ox = c.x - static_cast<float>(sw - 1) * 0.5f, oy = c.y - static_cast<float>(sh - 1) * 0.5f;
    const int ix = static_cast<int>(std::floor(ox)), iy = static_cast<int>(std::floor(oy));
    const float a = ox - static_cast<float>(ix), b = oy - static_cast<float>(iy);
    if (ix >= 0 && iy >= 0 && ix + sw < cols && iy + sh < rows) {
      // Inside the image, OpenCV evaluates each row as a sum of a left and a right
      // column term, deriving a pixel's left term from its neighbour's right term
      // (times (1 - a) / a, a kept away from 0). Same weights, but a different
      // float rounding: following it keeps the iteration on OpenCV's trajectory,
      // which matters where the iteration does not settle (no corner in view).
      const float ar = std::max(a, 0.0001f);
      const float wr0 = ar * (1.f - b), wr1 = ar * b;
      const double left_from_right = (1.0 - ar) / ar;
      for (int y = 0; y < sh; ++y) {
        const auto* r0 = image.ptr<unsigned char>(iy + y) + ix;
        const auto* r1 = image.ptr<unsigned char>(iy + y + 1) + ix;
        float* out = subpix_.data() + static_cast<std::ptrdiff_t>(y) * sw;
        float left = (1.f - ar) * ((1.f - b) * static_cast<float>(r0[0]) + b * static_cast<float>(r1[0]));
        for (int x = 0; x < sw; ++x) {
          const float right = wr0 * static_cast<float>(r0[x + 1]) + wr1 * static_cast<float>(r1[x + 1]);
          out[x] = left + right;
          left = static_cast<float>(right * left_from_right);
        }
      }
      return;
    }
    const float a11 = (1.f - a) * (1.f - b), a12 = a * (1.f - b), a21 = (1.f - a) * b, a22 = a * b;
    for (int y = 0; y < sh; ++y) {
      const auto* r0 = image.ptr<unsigned char>(std::clamp(iy + y, 0, rows - 1));
      const auto* r1 = image.ptr<unsigned char>(std::clamp(iy + y + 1, 0, rows - 1));
      float* out = subpix_.data() + static_cast<std::ptrdiff_t>(y) * sw;
      for (int x = 0; x < sw; ++x) {
        const int x0 = std::clamp(ix + x, 0, cols - 1), x1 = std::clamp(ix + x + 1, 0, cols - 1);
        out[x] = r0[x0] * a11 + r0[x1] * a12 + r1[x0] * a21 + r1[x1] * a22;
      }
    }
  };

  for (cv::Point2f& corner : corners) {
    const cv::Point2f start = corner;
    cv::Point2f q = start;
    int iter = 0;
    double err = 0;
    do {
      resample(q);
      // Normal equations of "every gradient orthogonal to its offset from q",
      // offsets relative to the window centre.
      double a = 0, b = 0, c = 0, bb1 = 0, bb2 = 0;
      for (int i = 0; i < wh; ++i) {
        const double py = i - hh;
        const float* row = subpix_.data() + static_cast<std::ptrdiff_t>(i + 1) * sw + 1;
        const float* m = mask_.data() + static_cast<std::ptrdiff_t>(i) * ww;
        for (int j = 0; j < ww; ++j) {
          const double w = m[j];
          const double gx = row[j + 1] - row[j - 1];
          const double gy = row[j + sw] - row[j - sw];
          const double gxx = gx * gx * w, gxy = gx * gy * w, gyy = gy * gy * w;
          const double px = j - hw;
          a += gxx;
          b += gxy;
          c += gyy;
          bb1 += gxx * px + gxy * py;
          bb2 += gxy * px + gyy * py;
        }
      }
      const double det = a * c - b * b;
      if (std::fabs(det) <= DBL_EPSILON * DBL_EPSILON) break;
      const double inv = 1.0 / det;
      const cv::Point2f next(static_cast<float>(q.x + c * inv * bb1 - b * inv * bb2),
                             static_cast<float>(q.y - b * inv * bb1 + a * inv * bb2));
      const double dx = next.x - q.x, dy = next.y - q.y;
      err = dx * dx + dy * dy;
      q = next;
      if (q.x < 0 || q.x >= static_cast<float>(cols) || q.y < 0 || q.y >= static_cast<float>(rows)) break;
    } while (++iter < max_iters && err > eps);
    // A step out of the window means the estimate is not trustworthy.
    if (std::fabs(q.x - start.x) > static_cast<float>(hw) || std::fabs(q.y - start.y) > static_cast<float>(hh))
      q = start;
    corner = q;
  }
  return true;
}

}  // namespace fabmark::markers::fixed
