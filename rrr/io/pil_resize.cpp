#include "rrr/io/pil_resize.h"

#include <algorithm>
#include <cmath>

#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr int kPrecisionBits = 32 - 8 - 2;

double BoxFilter(double x) { return (x > -0.5 && x <= 0.5) ? 1.0 : 0.0; }
double BilinearFilter(double x) {
  x = std::abs(x);
  return x < 1.0 ? 1.0 - x : 0.0;
}
double BicubicFilter(double x) {
  constexpr double a = -0.5;
  x = std::abs(x);
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1;
  if (x < 2.0) return (((x - 5) * x + 8) * x - 4) * a;
  return 0.0;
}
double Sinc(double x) {
  if (x == 0.0) return 1.0;
  x *= M_PI;
  return std::sin(x) / x;
}
double LanczosFilter(double x) { return (-3.0 <= x && x < 3.0) ? Sinc(x) * Sinc(x / 3) : 0.0; }

struct Filter {
  double (*function)(double);
  double support;
};

Filter FilterFor(PilFilter filter) {
  switch (filter) {
    case PilFilter::kBox: return {BoxFilter, 0.5};
    case PilFilter::kBilinear: return {BilinearFilter, 1.0};
    case PilFilter::kBicubic: return {BicubicFilter, 2.0};
    case PilFilter::kLanczos: return {LanczosFilter, 3.0};
    default: break;
  }
  RRR_CHECK(false) << "no convolution filter for nearest";
  return {BoxFilter, 0.5};
}

// Per output pixel: the first input index, the count, and fixed-point weights (ksize each).
struct Coefficients {
  int ksize = 0;
  std::vector<int> first, count;
  std::vector<int32_t> weights;
};

Coefficients Precompute(int in_size, double in0, double in1, int out_size, const Filter& filter) {
  const double scale = (in1 - in0) / out_size;
  const double filter_scale = std::max(scale, 1.0);
  const double support = filter.support * filter_scale;
  Coefficients c;
  c.ksize = static_cast<int>(std::ceil(support)) * 2 + 1;
  c.first.resize(out_size);
  c.count.resize(out_size);
  c.weights.assign(static_cast<size_t>(out_size) * c.ksize, 0);
  std::vector<double> k(c.ksize);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = in0 + (xx + 0.5) * scale;
    const double ss = 1.0 / filter_scale;
    int xmin = static_cast<int>(center - support + 0.5);
    if (xmin < 0) xmin = 0;
    int xmax = static_cast<int>(center + support + 0.5);
    if (xmax > in_size) xmax = in_size;
    xmax -= xmin;
    double ww = 0.0;
    for (int x = 0; x < xmax; ++x) {
      k[x] = filter.function((x + xmin - center + 0.5) * ss);
      ww += k[x];
    }
    for (int x = 0; x < c.ksize; ++x) {
      double w = x < xmax ? (ww != 0.0 ? k[x] / ww : k[x]) : 0.0;
      c.weights[static_cast<size_t>(xx) * c.ksize + x] = w < 0 ? static_cast<int32_t>(-0.5 + w * (1 << kPrecisionBits))
                                                               : static_cast<int32_t>(0.5 + w * (1 << kPrecisionBits));
    }
    c.first[xx] = xmin;
    c.count[xx] = xmax;
  }
  return c;
}

uint8_t Clip8(int64_t value) {
  if (value >= (int64_t{1} << kPrecisionBits << 8)) return 255;
  if (value <= 0) return 0;
  return static_cast<uint8_t>(value >> kPrecisionBits);
}

// Resamples rows [row_offset, row_offset + out.height) of `in` horizontally into `out`.
void ResampleHorizontal(const Image8& in, int row_offset, const Coefficients& c, Image8& out) {
  const int channels = in.channels;
  for (int y = 0; y < out.height; ++y) {
    const uint8_t* src = in.Row(y + row_offset);
    uint8_t* dst = out.Row(y);
    for (int xx = 0; xx < out.width; ++xx) {
      const int32_t* k = &c.weights[static_cast<size_t>(xx) * c.ksize];
      const int xmin = c.first[xx];
      for (int ch = 0; ch < channels; ++ch) {
        int64_t sum = 1 << (kPrecisionBits - 1);
        for (int x = 0; x < c.count[xx]; ++x) sum += static_cast<int64_t>(src[(x + xmin) * channels + ch]) * k[x];
        dst[xx * channels + ch] = Clip8(sum);
      }
    }
  }
}

void ResampleVertical(const Image8& in, const Coefficients& c, int first_shift, Image8& out) {
  const int channels = in.channels;
  for (int yy = 0; yy < out.height; ++yy) {
    const int32_t* k = &c.weights[static_cast<size_t>(yy) * c.ksize];
    const int ymin = c.first[yy] - first_shift;
    uint8_t* dst = out.Row(yy);
    for (int x = 0; x < out.width * channels; ++x) {
      int64_t sum = 1 << (kPrecisionBits - 1);
      for (int y = 0; y < c.count[yy]; ++y) sum += static_cast<int64_t>(in.Row(y + ymin)[x]) * k[y];
      dst[x] = Clip8(sum);
    }
  }
}

Image8 ResizeNearest(const Image8& in, int width, int height) {
  // PIL's nearest: source index floor((x + 0.5) * in / out), via its affine transform.
  Image8 out(width, height, in.channels);
  const double sx = static_cast<double>(in.width) / width, sy = static_cast<double>(in.height) / height;
  for (int y = 0; y < height; ++y) {
    const int src_y = std::min(in.height - 1, static_cast<int>((y + 0.5) * sy));
    for (int x = 0; x < width; ++x) {
      const int src_x = std::min(in.width - 1, static_cast<int>((x + 0.5) * sx));
      std::copy_n(in.Row(src_y) + src_x * in.channels, in.channels, out.Row(y) + x * in.channels);
    }
  }
  return out;
}

}  // namespace

Image8 PilResize(const Image8& image, int width, int height, PilFilter filter) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height * image.channels) {
    throw InputError("image", "", "malformed image buffer", "width * height * channels bytes");
  }
  if (width <= 0 || height <= 0) {
    throw InputError("resize", "", "target size " + std::to_string(width) + "x" + std::to_string(height),
                     "a positive width and height");
  }
  if (width == image.width && height == image.height) return image;  // PIL returns a copy
  if (filter == PilFilter::kNearest) return ResizeNearest(image, width, height);
  const Filter f = FilterFor(filter);
  const bool need_horizontal = width != image.width;
  const bool need_vertical = height != image.height;
  const Coefficients horizontal = Precompute(image.width, 0.0, image.width, width, f);
  const Coefficients vertical = Precompute(image.height, 0.0, image.height, height, f);
  const int first_row = vertical.first.front();
  const int last_row = vertical.first.back() + vertical.count.back();

  Image8 current = image;
  int shift = 0;
  if (need_horizontal) {
    // Only the rows the vertical pass reads are resampled horizontally, as in PIL.
    Image8 temp(width, need_vertical ? last_row - first_row : image.height, image.channels);
    ResampleHorizontal(image, need_vertical ? first_row : 0, horizontal, temp);
    current = std::move(temp);
    shift = need_vertical ? first_row : 0;
  }
  if (need_vertical) {
    Image8 out(current.width, height, current.channels);
    ResampleVertical(current, vertical, shift, out);
    return out;
  }
  return current;
}

Image8 PilCrop(const Image8& image, int left, int top, int width, int height) {
  if (width <= 0 || height <= 0) {
    throw InputError("crop", "", "crop size " + std::to_string(width) + "x" + std::to_string(height),
                     "a positive width and height");
  }
  Image8 out(width, height, image.channels);
  for (int y = 0; y < height; ++y) {
    const int sy = top + y;
    if (sy < 0 || sy >= image.height) continue;
    for (int x = 0; x < width; ++x) {
      const int sx = left + x;
      if (sx < 0 || sx >= image.width) continue;
      std::copy_n(image.Row(sy) + sx * image.channels, image.channels, out.Row(y) + x * image.channels);
    }
  }
  return out;
}

}  // namespace rrr
