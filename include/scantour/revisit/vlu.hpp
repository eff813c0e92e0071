#pragma once
// The visible-landmark-uncertainty (VLU) grid map of Ryu (2019), Eq. 1 to 4, computed by
// "visibility convolution": a layer of landmark Gaussians (mass 1 each) and a layer of the same
// Gaussians weighted by each landmark's covariance trace, both convolved with a circular sensor
// kernel (1 within the maximum range, a Gaussian fall-off beyond it). Then
//   visible = K * G,   VLU = (N - visible) tr_max + K * T.
// The convolution is linear (zero padding, no wrap-around) by a radix-2 FFT; a direct
// convolution and the direct counts of Eq. 1-2 are here to check it.

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "scantour/core/grid2d.hpp"
#include "scantour/core/status.hpp"

namespace scantour::revisit {

struct LandmarkEstimate {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
};

/// The fall-off widths of the two kernels (the paper's Fig. 3a and 3b), m.
inline constexpr double kSmallErrorKernelSigma = 0.25;
inline constexpr double kLargeErrorKernelSigma = 1.0;

struct VluOptions {
  double resolution = 0.5;                       ///< m per cell
  double max_range = 7.0;                        ///< sensor range, m
  double kernel_sigma = kSmallErrorKernelSigma;  ///< fall-off beyond the range, m
  /// The grid is the bounding box of the landmark means grown by this margin, m ("the size of
  /// the currently mapped area"), its cell corners on multiples of the resolution.
  double margin = 0.0;
  Status validate() const;
};

/// The circular sensor kernel, (2h+1) x (2h+1) cells centred on cell (h, h), with
/// h = ceil((max_range + 3 sigma) / resolution): 1 where the distance d between cell centres is
/// within max_range, exp(-(d - max_range)^2 / (2 sigma^2)) beyond it, 0 beyond 3 sigma.
Grid2D<double> sensor_kernel(double resolution, double max_range, double sigma);

/// Each landmark's Gaussian sampled at cell centres and scaled to total `weights[k]` on the grid
/// (weight 1 when `weights` is empty). A landmark whose Gaussian is narrower than a cell puts its
/// mass in the cell holding its mean. Landmarks off the grid are left out.
Grid2D<double> gaussian_layer(const GridGeometry& geo, const std::vector<LandmarkEstimate>& lms,
                              const std::vector<double>& weights);

/// Linear convolution with a centred odd-sized kernel, output on the layer's grid:
/// out(i, j) = sum_{a, b} layer(a, b) kernel(i - a + h, j - b + h). FFT and direct versions.
Grid2D<double> convolve_fft(const Grid2D<double>& layer, const Grid2D<double>& kernel);
Grid2D<double> convolve_direct(const Grid2D<double>& layer, const Grid2D<double>& kernel);

/// In-place radix-2 complex FFT of a power-of-two length (inverse scales by 1/n).
void fft(std::vector<std::complex<double>>& a, bool inverse);

/// Eq. 1-2 directly: the number of landmark means strictly within max_range of each cell centre.
Grid2D<double> visible_count_direct(const GridGeometry& geo,
                                    const std::vector<LandmarkEstimate>& lms, double max_range);

struct VluMap {
  GridGeometry geometry;
  Grid2D<double> visible;    ///< probabilistic number of visible landmarks (Fig. 4a)
  Grid2D<double> invisible;  ///< N - visible (Fig. 4b)
  Grid2D<double> trace_sum;  ///< convolved trace-weighted layer (Fig. 4c)
  Grid2D<double> vlu;        ///< Eq. 3 (Fig. 5)
  double tr_max = 0.0;       ///< Eq. 4
  int landmarks = 0;
};

/// Builds the map over the landmarks' bounding box (plus margin). Fails on no landmarks, a
/// non-finite mean or a covariance that is not symmetric positive definite.
Result<VluMap> build_vlu_map(const std::vector<LandmarkEstimate>& lms, const VluOptions& options);

}  // namespace scantour::revisit
