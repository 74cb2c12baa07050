#pragma once
/// @file opencv_peer.hpp
/// The CPU peer of the benchmark harness: SPEC.md sections 3-7 (and the section 8 blend) on a
/// G-buffer, written the way a user would write it with OpenCV 4 if the module did not exist,
/// and tuned, so that the module is compared with an honest alternative (the figures of
/// shared/LAVAPIPE.md), not a straw man.
///
/// How it runs (one `run` call):
///  1. per pixel, the filter inputs: m·S_α(k1), m·S_α(k2), m (section 5) and a_c = m·n_c
///     (section 6); background pixels give exact zeros whatever their other channels hold;
///  2. per scale σ, seven `cv::sepFilter2D` calls on single-channel CV_32F planes with
///     BORDER_REPLICATE (g⊗g on the three section-5 planes, g'(x)g(y) and g(x)g'(y) on a1, a2),
///     then one fused, vectorizable per-pixel loop: mask-normalized division, Di Zenzo λ,
///     σ^(2γ) normalization, tanh remap, emphasis and the combination of section 7;
///  3. with LOD, each scale's S is accumulated at once with its blend weight at σ(p).
/// With PeerOptions::skipBackground (the default) a row block is filtered only over the columns
/// where one of its outputs can be non-zero (the covered pixels, from a per-row extent found
/// while the mask plane is made), and exact zeros are written elsewhere.
/// The image is cut into horizontal stripes run under `cv::parallel_for_` (OpenCV 4.6's
/// sepFilter2D on float images is single-threaded), and each stripe into row blocks so that
/// the filtered planes stay in cache. A block's filters are called on a row range (ROI) of
/// the whole plane, so OpenCV reads the halo rows above and below it from the neighbouring
/// rows and replicates only at the image's true edges.
///
/// Conventions (SPEC section 4): OpenCV's filters are correlations, Σ_t f(x + t)·k(t); the
/// SPEC's convolution Σ_t f(x − t)·h(t) is obtained with the reversed kernel, which flips the
/// sign of the (odd) derivative kernel and leaves the (even) smoothing kernel unchanged.
///
/// Typical use:
///   auto peer = ar::peer::OpenCvPeer::create(params);     // validates, builds the kernels
///   ar::peer::PeerGBuffer in{nx, ny, mask, k1, k2};        // CV_32F planes, one size
///   ar::peer::PeerOutput out;
///   peer->run(in, out);                                    // out.Sx, out.Sy, ...
/// Outputs are (re)allocated only when the size changes, so repeated runs on frames of one
/// size allocate nothing.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/result.hpp"
#include "engine/descriptor/params.hpp"

namespace ar::peer {

/// The G-buffer channels the descriptor reads (SPEC.md section 2), as planar single-channel
/// CV_32F images of one size (continuous or not; ROIs are fine). Row 0 is the top row.
struct PeerGBuffer {
  cv::Mat nx, ny;  ///< camera-space normal components n.x, n.y
  cv::Mat mask;    ///< coverage m: a pixel is covered where m > 0.5
  cv::Mat k1, k2;  ///< raw curvatures
  cv::Mat depth;   ///< linear depth; read only with LodMode::Depth
};

/// What one run produces, every image CV_32F of the input's size.
struct PeerOutput {
  /// Section 5-6 channels of the single pipeline (SPEC section 11 names k1s, k2s, lambda, L):
  /// filled with LodMode::Off only, left empty with LOD (the peer blends only S, the
  /// descriptor a host consumes) and with PeerOptions::sOnly.
  cv::Mat k1s, k2s, lambda, L;
  cv::Mat Sx, Sy;  ///< S (SPEC section 7), after the LOD blend when one is used
  cv::Mat sigma;   ///< σ(p) (section 8) with LOD; empty with LodMode::Off
};

/// Execution options of the peer.
struct PeerOptions {
  /// Horizontal stripes run in parallel under cv::parallel_for_; 0 = cv::getNumThreads().
  int stripes = 0;
  /// Rows per block inside a stripe; 0 = automatic (enough rows that the halo of 2R rows
  /// costs little, few enough that a block's seven filtered planes stay in cache).
  int blockRows = 0;
  /// Store S alone (k1s, k2s, lambda and L left empty), as a host that consumes only S would
  /// and as the module's lean kernels do: what ar-bench times.
  bool sOnly = false;
  /// Filter only the columns of a row block where an output can be non-zero, and write exact
  /// zeros elsewhere: S (and, with LOD, the blend) is zero wherever m ≤ 0.5, so with S alone
  /// only the covered pixels of the block's rows are filtered; with every channel, the covered
  /// pixels of the block's rows and its 2R halo rows, widened by R (outside that, every
  /// filter window is background and every channel exactly zero). The same outputs to the
  /// bit as false (tested); an object on an empty background costs only its bounding boxes.
  bool skipBackground = true;
};

/// SPEC.md sections 3-8 with OpenCV on the CPU. Move-only value; not thread-safe (one run at
/// a time per object, each run uses every stripe).
class OpenCvPeer {
public:
  /// Validates `params` (the module's own validate()) and builds the kernels of every scale.
  /// α is used as given (resolve `AlphaMode::Auto` before). LodMode::Map is refused
  /// (InvalidArgument): the peer has no σ-map input.
  static Result<OpenCvPeer> create(const DescriptorParams& params, const PeerOptions& options = {});

  /// Computes the descriptor of `in`. InvalidArgument when a plane is missing, not CV_32F
  /// single-channel, or of another size than `nx` (depth: only checked with LodMode::Depth).
  /// OpenCV exceptions are caught and returned as Internal.
  Result<void> run(const PeerGBuffer& in, PeerOutput& out);

  const DescriptorParams& params() const { return params_; }
  /// σ of each pipeline (one without LOD, the M geometric scales with it).
  const std::vector<float>& scales() const { return scales_; }
  /// Stripes actually used per run.
  int stripes() const { return stripes_; }

private:
  struct Scale {
    float sigma = 0.0f;
    int radius = 0;
    cv::Mat smooth;      ///< g (even: the same reversed), 1×(2R+1) CV_32F
    cv::Mat derivative;  ///< g' reversed for correlation, 1×(2R+1) CV_32F
  };
  /// Per-stripe scratch: the seven filtered planes of one block and per-row buffers.
  struct Scratch {
    cv::Mat filtered[7];
    std::vector<float> row0, row1;
  };

  OpenCvPeer() = default;
  Result<void> checkInput(const PeerGBuffer& in) const;
  void allocate(int width, int height, PeerOutput& out);
  void prepareRows(const PeerGBuffer& in, PeerOutput& out, int y0, int y1, Scratch& scratch);
  void scaleRows(size_t scaleIndex, PeerOutput& out, int y0, int y1, Scratch& scratch);
  int blockRowsFor(const Scale& scale, int width) const;

  DescriptorParams params_{};
  PeerOptions options_{};
  std::vector<float> scales_;
  std::vector<Scale> kernels_;
  int stripes_ = 1;
  double K_ = 0.0;
  // Whole-image planes, reused between runs of one size.
  cv::Mat planes_[5];          ///< m·S_α(k1), m·S_α(k2), m, a1, a2
  cv::Mat lodIndex_, lodT_;    ///< σ(p) as (j, t): S = (1 − t)·S_j + t·S_{j+1}
  /// Per row, the first and one past the last covered column (first ≥ last: none).
  std::vector<int> coveredFirst_, coveredEnd_;
  std::vector<Scratch> scratch_;
};

} // namespace ar::peer
