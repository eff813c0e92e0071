#include "scantour/revisit/vlu.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace scantour::revisit {

Status VluOptions::validate() const {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    return Status::Invalid("VLU options: resolution = " + std::to_string(resolution) +
                           " must be positive");
  if (!(max_range > resolution) || !std::isfinite(max_range))
    return Status::Invalid("VLU options: max_range = " + std::to_string(max_range) +
                           " must exceed the resolution");
  if (!(kernel_sigma >= 0.0) || !std::isfinite(kernel_sigma))
    return Status::Invalid("VLU options: kernel_sigma = " + std::to_string(kernel_sigma) +
                           " must be non-negative");
  if (!(margin >= 0.0) || !std::isfinite(margin))
    return Status::Invalid("VLU options: margin = " + std::to_string(margin) +
                           " must be non-negative");
  return Status::Ok();
}

Grid2D<double> sensor_kernel(double resolution, double max_range, double sigma) {
  const int h = static_cast<int>(std::ceil((max_range + 3.0 * sigma) / resolution));
  GridGeometry g;
  g.resolution = resolution;
  g.width = g.height = 2 * h + 1;
  g.x0 = g.y0 = -(h + 0.5) * resolution;
  Grid2D<double> k(g, 0.0);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const double d = resolution * std::hypot(i - h, j - h);
      double v = 0.0;
      if (d < max_range)
        v = 1.0;
      else if (sigma > 0.0 && d <= max_range + 3.0 * sigma)
        v = std::exp(-(d - max_range) * (d - max_range) / (2.0 * sigma * sigma));
      k(i, j) = v;
    }
  return k;
}

Grid2D<double> gaussian_layer(const GridGeometry& geo, const std::vector<LandmarkEstimate>& lms,
                              const std::vector<double>& weights) {
  Grid2D<double> out(geo, 0.0);
  for (std::size_t n = 0; n < lms.size(); ++n) {
    const double w = weights.empty() ? 1.0 : weights[n];
    const auto home = geo.cell_of(lms[n].mean.x(), lms[n].mean.y());
    if (!home) continue;
    const Eigen::Matrix2d inv = lms[n].cov.inverse();
    const double sd = std::sqrt(std::max(lms[n].cov(0, 0), lms[n].cov(1, 1)));
    const int h = static_cast<int>(std::ceil(4.0 * sd / geo.resolution)) + 1;
    std::vector<std::pair<std::size_t, double>> cells;
    double total = 0.0;
    for (int j = home->second - h; j <= home->second + h; ++j)
      for (int i = home->first - h; i <= home->first + h; ++i) {
        if (!geo.contains(i, j)) continue;
        const Eigen::Vector2d d = geo.center(i, j).cast<double>() - lms[n].mean;
        const double v = std::exp(-0.5 * d.dot(inv * d));
        if (v > 0.0) cells.emplace_back(geo.index(i, j), v), total += v;
      }
    if (total < 1e-12) {
      out(home->first, home->second) += w;
      continue;
    }
    for (auto [idx, v] : cells) out[idx] += w * v / total;
  }
  return out;
}

void fft(std::vector<std::complex<double>>& a, bool inverse) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = 2.0 * std::numbers::pi / static_cast<double>(len) * (inverse ? 1.0 : -1.0);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0, 0.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
  if (inverse)
    for (auto& x : a) x /= static_cast<double>(n);
}

namespace {

std::size_t pow2_at_least(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

using Plane = std::vector<std::complex<double>>;

void fft2(Plane& a, std::size_t W, std::size_t H, bool inverse) {
  std::vector<std::complex<double>> line;
  line.resize(W);
  for (std::size_t j = 0; j < H; ++j) {
    std::copy(a.begin() + static_cast<std::ptrdiff_t>(j * W),
              a.begin() + static_cast<std::ptrdiff_t>((j + 1) * W), line.begin());
    fft(line, inverse);
    std::copy(line.begin(), line.end(), a.begin() + static_cast<std::ptrdiff_t>(j * W));
  }
  line.resize(H);
  for (std::size_t i = 0; i < W; ++i) {
    for (std::size_t j = 0; j < H; ++j) line[j] = a[j * W + i];
    fft(line, inverse);
    for (std::size_t j = 0; j < H; ++j) a[j * W + i] = line[j];
  }
}

}  // namespace

Grid2D<double> convolve_fft(const Grid2D<double>& layer, const Grid2D<double>& kernel) {
  const std::size_t w = static_cast<std::size_t>(layer.width()),
                    h = static_cast<std::size_t>(layer.height());
  const std::size_t kw = static_cast<std::size_t>(kernel.width()),
                    kh = static_cast<std::size_t>(kernel.height());
  // Full linear convolution is (w + kw - 1) x (h + kh - 1): pad to powers of two at least that.
  const std::size_t W = pow2_at_least(w + kw - 1), H = pow2_at_least(h + kh - 1);
  Plane a(W * H), b(W * H);
  for (std::size_t j = 0; j < h; ++j)
    for (std::size_t i = 0; i < w; ++i)
      a[j * W + i] = layer(static_cast<int>(i), static_cast<int>(j));
  for (std::size_t j = 0; j < kh; ++j)
    for (std::size_t i = 0; i < kw; ++i)
      b[j * W + i] = kernel(static_cast<int>(i), static_cast<int>(j));
  fft2(a, W, H, false);
  fft2(b, W, H, false);
  for (std::size_t k = 0; k < a.size(); ++k) a[k] *= b[k];
  fft2(a, W, H, true);
  // The full convolution's (i + hx, j + hy) is the centred output (i, j).
  const std::size_t hx = kw / 2, hy = kh / 2;
  Grid2D<double> out(layer.geometry(), 0.0);
  for (std::size_t j = 0; j < h; ++j)
    for (std::size_t i = 0; i < w; ++i)
      out(static_cast<int>(i), static_cast<int>(j)) = a[(j + hy) * W + (i + hx)].real();
  return out;
}

Grid2D<double> convolve_direct(const Grid2D<double>& layer, const Grid2D<double>& kernel) {
  Grid2D<double> out(layer.geometry(), 0.0);
  const int hx = kernel.width() / 2, hy = kernel.height() / 2;
  for (int j = 0; j < layer.height(); ++j)
    for (int i = 0; i < layer.width(); ++i) {
      double s = 0.0;
      for (int b = std::max(0, j - hy); b <= std::min(layer.height() - 1, j + hy); ++b)
        for (int a = std::max(0, i - hx); a <= std::min(layer.width() - 1, i + hx); ++a)
          s += layer(a, b) * kernel(i - a + hx, j - b + hy);
      out(i, j) = s;
    }
  return out;
}

Grid2D<double> visible_count_direct(const GridGeometry& geo,
                                    const std::vector<LandmarkEstimate>& lms, double max_range) {
  Grid2D<double> out(geo, 0.0);
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const Eigen::Vector2d c = geo.center(i, j).cast<double>();
      int n = 0;
      for (const auto& l : lms)
        if ((l.mean - c).norm() < max_range) ++n;
      out(i, j) = n;
    }
  return out;
}

Result<VluMap> build_vlu_map(const std::vector<LandmarkEstimate>& lms, const VluOptions& o) {
  if (Status s = o.validate(); !s.ok()) return s;
  if (lms.empty()) return Status::Invalid("VLU map: there are no registered landmarks");
  Eigen::Vector2d lo = lms[0].mean, hi = lms[0].mean;
  std::vector<double> traces;
  for (std::size_t k = 0; k < lms.size(); ++k) {
    const auto& l = lms[k];
    if (!l.mean.allFinite())
      return Status::Invalid("VLU map: landmark " + std::to_string(k) + " has a non-finite mean");
    Eigen::LLT<Eigen::Matrix2d> llt(l.cov);
    if (!l.cov.allFinite() || std::abs(l.cov(0, 1) - l.cov(1, 0)) > 1e-9 * (1 + l.cov.norm()) ||
        llt.info() != Eigen::Success)
      return Status::Invalid("VLU map: landmark " + std::to_string(k) +
                             " has a covariance that is not symmetric positive definite");
    lo = lo.cwiseMin(l.mean);
    hi = hi.cwiseMax(l.mean);
    traces.push_back(l.cov.trace());
  }
  VluMap m;
  GridGeometry g;
  g.resolution = o.resolution;
  // Cells on the global lattice of the resolution (corners at multiples of it).
  g.x0 = std::floor((lo.x() - o.margin) / o.resolution) * o.resolution;
  g.y0 = std::floor((lo.y() - o.margin) / o.resolution) * o.resolution;
  g.width = static_cast<int>(std::floor((hi.x() + o.margin - g.x0) / o.resolution)) + 1;
  g.height = static_cast<int>(std::floor((hi.y() + o.margin - g.y0) / o.resolution)) + 1;
  m.geometry = g;
  m.landmarks = static_cast<int>(lms.size());
  m.tr_max = *std::max_element(traces.begin(), traces.end());
  const Grid2D<double> K = sensor_kernel(o.resolution, o.max_range, o.kernel_sigma);
  m.visible = convolve_fft(gaussian_layer(g, lms, {}), K);
  m.trace_sum = convolve_fft(gaussian_layer(g, lms, traces), K);
  m.invisible = Grid2D<double>(g, 0.0);
  m.vlu = Grid2D<double>(g, 0.0);
  for (std::size_t k = 0; k < m.vlu.size(); ++k) {
    m.invisible[k] = m.landmarks - m.visible[k];
    m.vlu[k] = m.invisible[k] * m.tr_max + m.trace_sum[k];
  }
  return m;
}

}  // namespace scantour::revisit
