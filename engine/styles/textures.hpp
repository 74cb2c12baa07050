#pragma once
/// @file textures.hpp
/// Apparent Relief Maps (ARMs, SPEC section 9) and X-Toon textures (SPEC section 10), built in
/// or loaded from PNG/EXR files.
///
/// ARM orientation (SPEC section 9): column ↔ k1 from −1 (left edge) to +1 (right edge), row ↔
/// k2 from +1 (top row) to −1 (bottom row); a descriptor S is looked up at u = (S.x + 1)/2,
/// v = (1 − S.y)/2 with texel centres at ((i + 0.5)/W, (j + 0.5)/H), bilinear, clamp-to-edge.
/// Relief r = the first channel. Only k1 ≥ k2 is ever sampled; the built-ins are symmetric
/// across the diagonal anyway, so bilinear taps that straddle it read consistent values.
///
/// Value semantics (the choice documented in docs/STYLES.md): the texel value IS r, and cel
/// shading displays r as gray, as SPEC section 10 says. The built-ins come in two families:
///  - selection maps, r = how strongly a cue is selected (0 = filtered out): `nonplanar`
///    (Fig. 6a), `convex` (6b), `no-planes-no-saddles` (2b). Meant for minimal, exaggerated
///    and cartoon shading; in cel they show the selected cues light on a black plane colour.
///  - tone maps, texel = the gray cel displays, as SPEC section 9 words them: `convex-concave`
///    (6c: planes white 1, convex cues black 0, concave cues light gray 0.8) and `three-tone`
///    (6d: planes gray 0.5, convex black 0, concave white 1).
/// The regions are read from the shape index s = (θ + 45°)/90° of θ = atan2(S.y, S.x) folded
/// into [−135°, 45°] (cap s = 1, ridge 0.5, saddle 0, valley −0.5, cup −1) and from |S|
/// (plane near 0). All transitions are smoothsteps spanning ≥ 15 texels (antialiased).
///
/// X-Toon orientation (SPEC section 10): column ↔ d = max(n·l, 0) from 0 (left) to 1 (right),
/// row ↔ r from 1 (top row) to 0 (bottom row); texel centres as above. RGBA, linear; alpha
/// trims the texel over the base colour: out = mix(base, rgb, a).
///
/// Loaded files: values are taken as stored (no sRGB decode, see image_io.hpp), non-finite
/// samples are refused, the rest clamped to [0, 1].

#include <string>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/image/image.hpp"

namespace ar {

/// Resolution of every built-in ARM (square).
inline constexpr uint32_t kBuiltinArmSize = 256;
/// Resolution of every built-in X-Toon texture: width (d axis) × height (r axis).
inline constexpr uint32_t kBuiltinXToonWidth = 256;
inline constexpr uint32_t kBuiltinXToonHeight = 128;
/// Largest width or height of an ARM or X-Toon texture file: loadArm/loadXToon refuse a
/// larger one (InvalidArgument) from its header, before decoding it. 4096² RGBA floats are
/// 256 MiB: a few hundred KB of compressed PNG/EXR must not cost more (an 8192² EXR of 935
/// bytes took 10 s to decode under ASan).
inline constexpr uint32_t kMaxTextureSide = 4096;

/// "nonplanar", "convex", "convex-concave", "three-tone", "no-planes-no-saddles".
std::vector<std::string> builtinArmNames();

/// A built-in ARM, 256×256, one channel. InvalidArgument for an unknown name (the message
/// lists the known ones).
Result<Image> builtinArm(const std::string& name);

/// "warm-fade" (Fig. 7b), "inverted" (7c), "subtle-trim" (7d).
std::vector<std::string> builtinXToonNames();

/// A built-in X-Toon texture, 256×128, RGBA. InvalidArgument for an unknown name.
Result<Image> builtinXToon(const std::string& name);

/// A built-in ARM name, or else a PNG/EXR file path. Checks the shape (≥ 2×2, 1–4 channels),
/// refuses non-finite samples (ParseError), clamps the rest to [0, 1], then collapseGrayArm.
/// Errors: FileNotFound naming both possibilities when it is neither; those of loadImage.
Result<Image> loadArm(const std::string& fileOrName);

/// What loadArm does to every image it loads: an RGB(A) image whose three colour channels are
/// equal in every texel is a gray ARM, returned as gray (gray + alpha for RGBA), so that it
/// behaves exactly like the one-channel file (cel shows it as ink). Other images unchanged.
Image collapseGrayArm(Image image);

/// As loadArm, for X-Toon textures.
Result<Image> loadXToon(const std::string& fileOrName);

/// Writes DIR/arm-NAME.png and DIR/xtoon-NAME.png for every built-in, 16-bit PNG, values as
/// data (no sRGB encoding): reloading gives the generated values within 0.5/65535. Creates
/// DIR (and parents) if needed. Errors: IoError naming the path that could not be written.
Result<void> exportBuiltinTextures(const std::string& dir);

} // namespace ar
