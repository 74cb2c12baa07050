#pragma once
/// @file style_pass.hpp
/// The shading styles of SPEC section 10 as GPU passes of the render graph, owned by one
/// StyleStage: the relief lookup (relief_pass.hpp) and one pointwise compute pass per enabled
/// style, each writing its own linear RGBA32F image.
///
/// Typical use:
///   auto stage = StyleStage::create(ctx, params, {Style::Cel, Style::Exaggerated});
///   // the G-buffer pass rasterizes (*stage)->normalLevelCount() normal levels if needed
///   auto out = (*stage)->addTo(graph, S, gbuffer);
///   graph.markOutput(out->of(Style::Cel));            // unmarked styles are culled
///   auto compiled = CompiledGraph::compile(ctx, std::move(graph));
///   ... record ...; (*stage)->setParams(newParams); ... record again (no recompilation) ...
///
/// Inputs: the descriptor S (RG32F, SPEC section 7/8), the G-buffer normal image (RGBA32F
/// (n, m), passes/gbuffer_layout.hpp) and, for exaggerated shading, the normal levels
/// n_0..n_N (RGBA32F (n_i, m)). Every output is the input's size; background pixels (m = 0)
/// take StyleParams::background (alpha 1 everywhere), the relief image holds 0 there.
///
/// Per-style kernels (glsl/): relief_lookup.comp, style_cel.comp, style_cartoon.comp,
/// style_minimal.comp, style_exaggerated.comp, style_descriptor.comp; shared formulas in
/// glsl/ar_style.glsl. Each reads two storage images (exaggerated: N + 2) and at most one
/// texture, once per pixel. Formulas and every choice: docs/STYLES.md.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/graph/render_graph.hpp"
#include "engine/image/image.hpp"
#include "engine/styles/style_params.hpp"
#include "passes/gbuffer_layout.hpp"
#include "passes/style_textures.hpp"

namespace ar {

class VulkanContext;

/// Handles of the images a StyleStage added to a graph.
struct StyleImages {
  ImageHandle relief;                  ///< R32F relief r (SPEC section 11 channel `relief`)
  std::array<ImageHandle, 5> styles;   ///< RGBA32F per Style (enum order); invalid when not enabled
  /// The output of `style` (invalid handle when the stage does not render it).
  ImageHandle of(Style style) const { return styles[static_cast<size_t>(style)]; }
};

/// Checks that `image` can serve as an ARM or X-Toon texture: valid shape, ≥ 2×2, 1–4
/// channels, every sample finite and in [0, 1] (loadArm/loadXToon clamp file data into that
/// range; an in-memory image outside it is refused rather than silently changed).
/// InvalidArgument naming `what` otherwise.
Result<void> checkStyleTexture(const Image& image, const std::string& what);

/// The texels of `image` expanded to RGBA as ref::expandRgba does: 1 gray → (g, g, g, 1),
/// 2 gray + alpha → (g, g, g, a), 3 RGB → (r, g, b, 1), 4 as is.
TexelData toTexelData(const Image& image);

/// The push constants of `params` (which must be valid): light normalized.
StylePushConstants makeStylePushConstants(const StyleParams& params);

/// Owner of the style passes' shared state: the uploaded ARM and X-Toon textures and the
/// record-time parameters. One stage may be added to several graphs (e.g. after a resize);
/// the passes share its state, so setParams affects every graph it was added to. The passes
/// keep that state alive, so a compiled graph may outlive the stage.
///
/// What changes without recompiling the graph: every StyleParams field except `levels` —
/// light, colours, band width, a, ambient, β_max take effect at the next recording; a new
/// `arm` / `xtoon` name or path is loaded and uploaded (any size; a different size rewrites
/// the kernels' descriptor sets). What needs a new stage and graph: the set of styles, and
/// `levels` when exaggerated shading is enabled (it fixes the number of normal-level images).
///
/// Texture changes (setParams with a new arm/xtoon, setArm, setXToon) upload with a queue
/// submission and may replace the GPU image: call them only when the GPU has finished every
/// submitted recording of the graphs using this stage, then re-record. Parameter-only changes
/// have no such constraint (push constants are copied when recording).
class StyleStage {
public:
  /// Validates `params`, loads params.arm (and params.xtoon when cartoon is enabled) with
  /// loadArm/loadXToon and uploads them. `styles` may be empty (relief only); duplicates are
  /// ignored. Errors: InvalidArgument (params), those of loadArm/loadXToon, UnsupportedDevice.
  static Result<std::unique_ptr<StyleStage>> create(const VulkanContext& ctx, const StyleParams& params,
                                                    const std::vector<Style>& styles);
  ~StyleStage();
  StyleStage(const StyleStage&) = delete;
  StyleStage& operator=(const StyleStage&) = delete;

  /// Declares, in `graph`, the relief image ("relief", R32F) with its lookup pass and, per
  /// enabled style, an RGBA32F image "style.<name>" with its pass ("Style <name>"). Nothing is
  /// marked as output: the caller marks what it wants, and the graph culls the rest (the
  /// relief pass too when nothing needs r). InvalidArgument when `descriptor` is not RG32F,
  /// gbuffer.normal not RGBA32F or not the descriptor's size, or (exaggerated) when
  /// gbuffer.normalLevels does not hold normalLevelCount() RGBA32F images of that size.
  Result<StyleImages> addTo(RenderGraph& graph, ImageHandle descriptor, const GBufferImages& gbuffer) const;

  /// Switches parameters between recordings (see the class comment). Validates first; on any
  /// error nothing changes. InvalidArgument also when `levels` differs while exaggerated
  /// shading is enabled. A texture is reloaded only when its name differs from the one of the
  /// previous setParams/create (so a texture given by setArm/setXToon stays until then).
  Result<void> setParams(const StyleParams& params);

  /// Uses `arm` (checked with checkStyleTexture) as the ARM from now on, in every pass.
  Result<void> setArm(const Image& arm);
  /// As setArm, and `name` becomes params().arm, as if a file of that name had been loaded:
  /// a later setParams keeps this texture while its `arm` is `name`, and loads any other.
  Result<void> setArm(const Image& arm, const std::string& name);
  /// Uses `xtoon` as the X-Toon texture (InvalidArgument when cartoon is not enabled).
  Result<void> setXToon(const Image& xtoon);

  const StyleParams& params() const { return params_; }
  /// The enabled styles, in the order given, without duplicates.
  const std::vector<Style>& styles() const { return styles_; }
  bool hasStyle(Style style) const;
  /// Whether the G-buffer must provide the multi-scale normals (exaggerated is enabled).
  bool needsNormalLevels() const { return hasStyle(Style::Exaggerated); }
  /// How many normal-level images addTo expects in GBufferImages::normalLevels: N + 1
  /// (levels n_0..n_N, N = StyleParams::levels) when exaggerated is enabled, else 0.
  int normalLevelCount() const;

private:
  StyleStage() = default;
  StyleParams params_;
  std::vector<Style> styles_;
  std::shared_ptr<StyleResources> resources_;
};

} // namespace ar
