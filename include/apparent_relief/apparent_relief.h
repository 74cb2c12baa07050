/*
 * apparent_relief.h — the C ABI of the Apparent Relief module (Vergne, Barla, Granier,
 * Schlick, "Apparent relief: a shape descriptor for stylized shading", NPAR 2008).
 *
 * C99, usable from C, C++, C#, Rust and engine plugin code. No exception, no C++ type and
 * no Vulkan loader dependency crosses this boundary: the host passes its Vulkan handles and
 * its vkGetInstanceProcAddr / vkGetDeviceProcAddr; every failure is an ArResult plus a
 * message sent to the context's message callback (and kept for arGetLastError).
 *
 * The sequence of calls (docs/INTEGRATION.md has the whole guide):
 *
 *   ArContextCreateInfo ci = AR_CONTEXT_CREATE_INFO_INIT;   (fill instance, device, ...)
 *   arCreateContext(&ci, &ctx);                              once per VkDevice
 *   arCreateMesh(ctx, &meshInfo, &mesh);                     curvatures computed on the CPU
 *   arGetMeshCurvatures(mesh, k1k2, vertexCount);            per-vertex k1, k2 for the host's G-buffer
 *   arCreateView(ctx, &viewInfo, &view);                     one per output resolution / camera
 *   per frame:
 *     arSetViewCamera(view, &camera);  arSetViewParams(view, &params);   (optional)
 *     arSetViewArmData(view, &texels);                      (optional: an ARM from memory)
 *     arRecordView(view, cmd, &recordInfo);                 into the host's command buffer
 *     (the host submits cmd)
 *     arGetViewPassTimings(view, frame, timings, &n);       (optional, once that frame's fence signalled)
 *   arResizeView(view, w, h);                                after the host waited for the GPU
 *   arDestroyView / arDestroyMesh / arDestroyContext         after the host waited for the GPU
 *
 * Record-only: after arCreateContext the module never submits to or waits on any queue.
 * Uploads (meshes, Gaussian tap tables, ARM and X-Toon textures) are staged in host-visible
 * memory and recorded into the next command buffer given to arRecordView or
 * arRecordUploads, with their barriers. Staging memory is kept until arReleaseStaging.
 *
 * Every struct that can grow carries `structSize` (set it to sizeof(the struct), or use the
 * AR_..._INIT macros): the module reads only the fields that the given size covers and
 * refuses a size smaller than the first published version of the struct
 * (AR_ERROR_STRUCT_SIZE). Fields are appended only, never reordered.
 */
#ifndef APPARENT_RELIEF_H
#define APPARENT_RELIEF_H

#include <stddef.h>
#include <stdint.h>

#include <vulkan/vulkan_core.h>

#define AR_VERSION_MAJOR 0
#define AR_VERSION_MINOR 2
#define AR_VERSION_PATCH 0
/** Encoded as Vulkan's VK_MAKE_VERSION: major << 22 | minor << 12 | patch. */
#define AR_MAKE_VERSION(major, minor, patch) \
  ((((uint32_t)(major)) << 22) | (((uint32_t)(minor)) << 12) | ((uint32_t)(patch)))
#define AR_VERSION AR_MAKE_VERSION(AR_VERSION_MAJOR, AR_VERSION_MINOR, AR_VERSION_PATCH)

#if defined(_WIN32)
#if defined(AR_BUILDING_SHARED)
#define AR_API __declspec(dllexport)
#elif defined(AR_USING_SHARED)
#define AR_API __declspec(dllimport)
#else
#define AR_API
#endif
#elif defined(__GNUC__)
#define AR_API __attribute__((visibility("default")))
#else
#define AR_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------
 * Results, messages, allocation
 * ------------------------------------------------------------------------------------- */

/** Every entry point returns one of these (values are stable: append only). */
typedef enum ArResult {
  AR_SUCCESS = 0,
  AR_ERROR_INVALID_ARGUMENT = -1,   /**< a null pointer, an out-of-range value, an unknown enum */
  AR_ERROR_INVALID_HANDLE = -2,     /**< a null or already destroyed handle */
  AR_ERROR_STRUCT_SIZE = -3,        /**< structSize smaller than the struct's first version */
  AR_ERROR_FILE_NOT_FOUND = -4,     /**< an input file does not exist or cannot be opened */
  AR_ERROR_PARSE = -5,              /**< an input file is malformed */
  AR_ERROR_INVALID_MESH = -6,       /**< empty, degenerate or unusable geometry */
  AR_ERROR_UNSUPPORTED_DEVICE = -7, /**< Vulkan 1.3, a feature or a format the module needs is missing */
  AR_ERROR_UNSUPPORTED_FORMAT = -8, /**< an image's format, usage or size does not fit its role */
  AR_ERROR_VULKAN = -9,             /**< a Vulkan call failed; the message names it and its VkResult */
  AR_ERROR_OUT_OF_MEMORY = -10,     /**< host or device memory exhausted, or a request beyond limits */
  AR_ERROR_INVALID_STATE = -11,     /**< a call out of order (e.g. a command buffer not recording) */
  AR_ERROR_INTERNAL = -12           /**< a broken invariant inside the module (a bug: please report) */
} ArResult;

/** Name of a result ("AR_ERROR_INVALID_ARGUMENT"); never NULL, also for unknown values. */
AR_API const char* arResultString(ArResult result);

/** The version the library was built as, AR_MAKE_VERSION encoded. */
AR_API uint32_t arGetVersion(void);

typedef enum ArMessageSeverity {
  AR_MESSAGE_SEVERITY_VERBOSE = 0,
  AR_MESSAGE_SEVERITY_INFO = 1,
  AR_MESSAGE_SEVERITY_WARNING = 2,
  AR_MESSAGE_SEVERITY_ERROR = 3
} ArMessageSeverity;

/** Receives every module message; `message` is valid only during the call. May be called
 *  from any thread that calls into the module with that context. */
typedef void (*ArMessageCallback)(ArMessageSeverity severity, const char* message, void* userData);

/** Host CPU allocator. Used for the module's handle objects and forwarded as
 *  VkAllocationCallbacks to every Vulkan object the module creates (docs/INTEGRATION.md,
 *  "Memory", says what else allocates). All three functions or none; `alignment` is a
 *  power of two; reallocate(NULL, ...) allocates, reallocate(p, 0, ...) frees. */
typedef struct ArAllocationCallbacks {
  void* userData;
  void* (*allocate)(void* userData, size_t size, size_t alignment);
  void* (*reallocate)(void* userData, void* memory, size_t size, size_t alignment);
  void (*free)(void* userData, void* memory);
} ArAllocationCallbacks;

/** Host device-memory allocator: when set, every VkDeviceMemory the module needs comes
 *  from it (the host may sub-allocate nothing: each call must return a whole allocation
 *  of info->allocationSize bytes of type info->memoryTypeIndex). */
typedef struct ArDeviceMemoryCallbacks {
  void* userData;
  VkResult (*allocate)(void* userData, const VkMemoryAllocateInfo* info, VkDeviceMemory* memory);
  void (*free)(void* userData, VkDeviceMemory memory);
} ArDeviceMemoryCallbacks;

/* ---------------------------------------------------------------------------------------
 * Context: one per VkDevice
 * ------------------------------------------------------------------------------------- */

typedef struct ArContext_T* ArContext;
typedef struct ArMesh_T* ArMesh;
typedef struct ArView_T* ArView;
typedef struct ArDeformer_T* ArDeformer;

/** What a host hands over. The device must have been created with Vulkan 1.3 and the
 *  features synchronization2, dynamicRendering and maintenance4 enabled. */
typedef struct ArContextCreateInfo {
  uint32_t structSize;                  /**< sizeof(ArContextCreateInfo) */
  VkInstance instance;
  VkPhysicalDevice physicalDevice;
  VkDevice device;
  uint32_t queueFamilyIndex;            /**< family of the command buffers given to arRecord*; needs graphics + compute */
  PFN_vkGetInstanceProcAddr getInstanceProcAddr;
  PFN_vkGetDeviceProcAddr getDeviceProcAddr;
  ArMessageCallback messageCallback;    /**< NULL: warnings and errors go to stderr */
  void* messageUserData;
  const ArAllocationCallbacks* allocator;             /**< NULL: the C heap */
  const ArDeviceMemoryCallbacks* deviceMemory;        /**< NULL: vkAllocateMemory */
  uint32_t threadCount;                 /**< CPU threads for mesh preparation; 0 = hardware concurrency */
} ArContextCreateInfo;
#define AR_CONTEXT_CREATE_INFO_INIT {sizeof(ArContextCreateInfo), 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}

/** Checks the device (AR_ERROR_UNSUPPORTED_DEVICE naming the missing feature) and loads the
 *  device functions through the host's getDeviceProcAddr. Submits nothing. */
AR_API ArResult arCreateContext(const ArContextCreateInfo* info, ArContext* context);
/** The host must have waited for every command buffer the module recorded into. NULL: no-op. */
AR_API void arDestroyContext(ArContext context);

/** The last error message of a call with this context on this thread ("" when none). Also
 *  accepts NULL, for errors of arCreateContext. Valid until the next call on the thread. */
AR_API const char* arGetLastError(ArContext context);

/** Records every pending upload (staged meshes, tap tables, textures) into `cmd` (recording,
 *  queue family of the context), each followed by the barrier that makes it visible to any
 *  later command. arRecordView does this itself; call it to upload earlier. */
AR_API ArResult arRecordUploads(ArContext context, VkCommandBuffer cmd);
/** Frees the staging memory of uploads recorded so far. Call once the GPU has finished the
 *  command buffers that carried them (e.g. after the first frame's fence). */
AR_API ArResult arReleaseStaging(ArContext context);

/* ---------------------------------------------------------------------------------------
 * Meshes: object space on the CPU (Rusinkiewicz 2004 curvatures, multi-scale normals)
 * ------------------------------------------------------------------------------------- */

typedef struct ArMeshCreateInfo {
  uint32_t structSize;                  /**< sizeof(ArMeshCreateInfo) */
  const float* positions;               /**< vertexCount xyz triples, object space */
  uint32_t positionStride;              /**< bytes between vertices; 0 = 12 */
  uint32_t vertexCount;
  const uint32_t* indices;              /**< triangle list, counter-clockwise front faces */
  uint32_t indexCount;                  /**< a multiple of 3 */
  const float* normals;                 /**< optional unit normals (same stride rule); NULL = computed */
  uint32_t normalStride;                /**< 0 = 12 */
  uint32_t multiScaleLevels;            /**< N of the exaggerated style's normal levels; 0 = none */
  const char* name;                     /**< optional, for messages */
} ArMeshCreateInfo;
#define AR_MESH_CREATE_INFO_INIT {sizeof(ArMeshCreateInfo), 0, 0, 0, 0, 0, 0, 0, 0, 0}

typedef struct ArMeshFileInfo {
  uint32_t structSize;                  /**< sizeof(ArMeshFileInfo) */
  const char* path;                     /**< glTF 2.0 (.gltf, .glb), OBJ, PLY, OFF or STL */
  uint32_t multiScaleLevels;            /**< as in ArMeshCreateInfo */
} ArMeshFileInfo;
#define AR_MESH_FILE_INFO_INIT {sizeof(ArMeshFileInfo), 0, 0}

/** Facts about a prepared mesh. */
typedef struct ArMeshInfo {
  uint32_t structSize;                  /**< set by the caller: sizeof(ArMeshInfo) */
  uint32_t vertexCount;                 /**< as given (file meshes: after import) */
  uint32_t triangleCount;               /**< after repair (degenerate/duplicate faces dropped) */
  uint32_t multiScaleLevels;
  float autoAlpha;                      /**< 90th percentile of max(|k1|,|k2|) (SPEC section 3) */
  float featureSize;                    /**< median edge length */
  float boundsMin[3];
  float boundsMax[3];
} ArMeshInfo;

/** Repairs, welds and computes curvatures (and the normal levels) on the CPU; the GPU copy
 *  is staged for the next recorded upload. The host's arrays are not kept. */
AR_API ArResult arCreateMesh(ArContext context, const ArMeshCreateInfo* info, ArMesh* mesh);
AR_API ArResult arCreateMeshFromFile(ArContext context, const ArMeshFileInfo* info, ArMesh* mesh);
/** No view may still use it, and the GPU must have finished with it. NULL: no-op. */
AR_API void arDestroyMesh(ArMesh mesh);
AR_API ArResult arGetMeshInfo(ArMesh mesh, ArMeshInfo* info);
/** Writes `vertexCount` (k1, k2) pairs (k1 ≥ k2, convex positive, 1/mesh units) into
 *  `k1k2` (2·vertexCount floats), in the host's vertex order: what the host's G-buffer
 *  shader takes as a vertex attribute (include/apparent_relief/ar_gbuffer.glsl). */
AR_API ArResult arGetMeshCurvatures(ArMesh mesh, float* k1k2, uint32_t vertexCount);
/** Positions (xyz) and normals (xyz) of the prepared mesh, vertexCount each (file meshes:
 *  what the importer produced, transforms baked), and its triangle indices. Any pointer may
 *  be NULL; counts must match ArMeshInfo. */
AR_API ArResult arGetMeshGeometry(ArMesh mesh, float* positions, float* normals, uint32_t vertexCount,
                                  uint32_t* indices, uint32_t indexCount);

/* ---------------------------------------------------------------------------------------
 * Parameters (SPEC.md sections 3-10). Fill with arDefault*Params, then change fields.
 * ------------------------------------------------------------------------------------- */

typedef enum ArLodMode {
  AR_LOD_OFF = 0, AR_LOD_UNIFORM = 1, AR_LOD_DEPTH = 2, AR_LOD_FOCUS = 3
} ArLodMode;

/** How the Gaussian filters are computed (DescriptorParams::filter in the C++ API). */
typedef enum ArFilterMode {
  AR_FILTER_EXACT = 0,   /**< SPEC's kernels at full resolution: the definition (default) */
  AR_FILTER_PYRAMID = 1  /**< fast mode: scales σ ≥ 2·pyramidMinSigma filtered on a reduced
                              copy of the G-buffer; max |ΔS| ≤ 0.01 against exact at the
                              default pyramidMinSigma (docs/PERFORMANCE.md) */
} ArFilterMode;

typedef struct ArDescriptorParams {
  uint32_t structSize;                  /**< sizeof(ArDescriptorParams) */
  float sigma;                          /**< Gaussian scale in pixels, [0.5, 64]; default 2 */
  float alpha;                          /**< curvature scaling α > 0; 0 = the mesh's automatic α */
  int32_t bits;                         /**< B of the constant K, [2, 24]; default 8 */
  float gamma;                          /**< scale normalization exponent, [0, 2]; default 1 */
  float alphaL;                         /**< curvedness scaling αL, (0, 1e6]; default 0.1 */
  float beta;                           /**< emphasis β, [-10, 10]; default 0 */
  float epsilon;                        /**< transition width ε, (0, 1]; default 0.05 */
  ArLodMode lod;                        /**< default AR_LOD_OFF */
  int32_t scales;                       /**< LOD: number of scales M, [2, 8]; default 4 */
  float sigmaMin, sigmaMax;             /**< LOD: scale range; default 1, 8 */
  float depthNear, depthFar;            /**< AR_LOD_DEPTH: linear depths; default 1, 10 */
  float sigmaNear, sigmaFar;            /**< AR_LOD_DEPTH: scales at them; default 1, 8 */
  float focusX, focusY;                 /**< AR_LOD_FOCUS: focus point in pixels (x right, y down) */
  float focusRadius;                    /**< AR_LOD_FOCUS: radius where σ reaches sigmaMax; default 256 */
  /* Added in 0.2: a struct whose structSize ends before here (a 0.1 host) gets their defaults. */
  ArFilterMode filter;                  /**< default AR_FILTER_EXACT; fixed when the view is created */
  float pyramidMinSigma;                /**< AR_FILTER_PYRAMID: smallest σ at a reduced level, [2, 64]; default 2 */
} ArDescriptorParams;

typedef struct ArStyleParams {
  uint32_t structSize;                  /**< sizeof(ArStyleParams) */
  float light[3];                       /**< towards the light, camera space; need not be unit */
  float background[3];                  /**< linear RGB of uncovered pixels */
  float baseColor[3];                   /**< cartoon: the colour X-Toon alpha trims towards */
  const char* arm;                      /**< ARM: built-in name or PNG/EXR path (copied) */
  const char* xtoon;                    /**< X-Toon texture: built-in name or PNG/EXR path (copied) */
  float minimalBand;                    /**< minimal: smooth band width, [0, 1] */
  float exaggerationA;                  /**< exaggerated: clamping coefficient a, (0, 1000] */
  float ambient;                        /**< exaggerated: ambient, [0, 1] */
  float betaMax;                        /**< exaggerated: β_max, [0, 30] */
  uint32_t levels;                      /**< exaggerated: N, [1, 16] (fixed at view creation) */
} ArStyleParams;

/** Fill with the module's defaults (structSize set). */
AR_API void arDefaultDescriptorParams(ArDescriptorParams* params);
AR_API void arDefaultStyleParams(ArStyleParams* params);

/* ---------------------------------------------------------------------------------------
 * Views: one per output resolution (and camera); compiled once, recorded every frame
 * ------------------------------------------------------------------------------------- */

/** Shading styles (bits of ArViewCreateInfo::styles). */
typedef enum ArStyleBits {
  AR_STYLE_CEL_BIT = 1u << 0,
  AR_STYLE_CARTOON_BIT = 1u << 1,
  AR_STYLE_MINIMAL_BIT = 1u << 2,
  AR_STYLE_EXAGGERATED_BIT = 1u << 3,
  AR_STYLE_DESCRIPTOR_BIT = 1u << 4
} ArStyleBits;

/** What a view can write into host images (ArOutputImage::output). */
typedef enum ArOutput {
  AR_OUTPUT_CEL = 0,          /**< style colours, linear RGB, alpha 1 */
  AR_OUTPUT_CARTOON = 1,
  AR_OUTPUT_MINIMAL = 2,
  AR_OUTPUT_EXAGGERATED = 3,
  AR_OUTPUT_DESCRIPTOR = 4,
  AR_OUTPUT_S = 5,            /**< the descriptor S (x, y) in R, G */
  AR_OUTPUT_L = 6,            /**< L after normalization and emphasis, in R */
  AR_OUTPUT_LAMBDA = 7,       /**< λ, in R */
  AR_OUTPUT_SMOOTHED_CURVATURE = 8,  /**< (k̂1*, k̂2*) in R, G */
  AR_OUTPUT_SIGMA = 9,        /**< σ(p), in R */
  AR_OUTPUT_RELIEF = 10,      /**< relief r, in R */
  AR_OUTPUT_CURVATURE = 11,   /**< the G-buffer's curvature image as the descriptor reads it: raw k1, k2 in R, G,
                                   linear depth in B, coverage m in A (RGBA32F; background 0). Rasterized or
                                   imported from the host's G-buffer (after the import's background zeroing) */
  AR_OUTPUT_COUNT = 12
} ArOutput;

/** Where the G-buffer comes from. */
typedef enum ArGBufferSource {
  AR_GBUFFER_MESH = 0,        /**< the module rasterizes ArViewCreateInfo::mesh itself */
  AR_GBUFFER_HOST = 1         /**< the host's images, given to every arRecordView (ArRecordInfo::gbuffer) */
} ArGBufferSource;

typedef struct ArViewCreateInfo {
  uint32_t structSize;                  /**< sizeof(ArViewCreateInfo) */
  uint32_t width, height;               /**< output resolution in pixels */
  ArGBufferSource gbufferSource;
  ArMesh mesh;                          /**< AR_GBUFFER_MESH: the mesh to draw (kept referenced) */
  uint32_t styles;                      /**< ArStyleBits */
  uint32_t outputs;                     /**< bits (1u << ArOutput) the host will ask for; styles are implied */
  const ArDescriptorParams* descriptor; /**< NULL: defaults */
  const ArStyleParams* style;           /**< NULL: defaults */
  uint32_t maxFramesInFlight;           /**< recordings of this view the GPU may run at once; 0 = 3 */
} ArViewCreateInfo;
#define AR_VIEW_CREATE_INFO_INIT {sizeof(ArViewCreateInfo), 0, 0, AR_GBUFFER_MESH, 0, 0, 0, 0, 0, 0}

/** Validates everything (AR_ERROR_INVALID_ARGUMENT naming the field), creates the kernels
 *  and compiles the frame graph. Device-local images are created; uploads are staged. */
AR_API ArResult arCreateView(ArContext context, const ArViewCreateInfo* info, ArView* view);
/** The GPU must have finished every recording of the view. NULL: no-op. */
AR_API void arDestroyView(ArView view);
/** New resolution; kernels and textures are kept, images and the graph are rebuilt. The GPU
 *  must have finished every recording of the view. */
AR_API ArResult arResizeView(ArView view, uint32_t width, uint32_t height);

/** Camera of the view (AR_GBUFFER_MESH). Matrices are column-major (GLM/glTF order):
 *  view = world → camera (rigid; camera looks down −Z, +Y up), projection = camera → Vulkan
 *  clip space with y pointing down the image and depth in [0, 1]. */
typedef struct ArCamera {
  uint32_t structSize;                  /**< sizeof(ArCamera) */
  float view[16];
  float projection[16];
} ArCamera;
AR_API ArResult arSetViewCamera(ArView view, const ArCamera* camera);
/** Builds the projection arSetViewCamera expects (perspective, y down, depth 0..1). */
AR_API void arPerspective(float fovY, float aspect, float zNear, float zFar, float projection[16]);

/** Per-frame parameters: takes effect at the next arRecordView, nothing is re-created.
 *  Either pointer may be NULL (unchanged). Refused (AR_ERROR_INVALID_ARGUMENT, nothing
 *  changed) when a field needs a new view: sigma without LOD, lod on/off, scales,
 *  sigmaMin/Max with LOD, levels. A new arm/xtoon name loads that texture and stages its
 *  upload: the GPU must have finished every recording of the view first. */
AR_API ArResult arSetViewParams(ArView view, const ArDescriptorParams* descriptor, const ArStyleParams* style);

/** An image in host memory, e.g. an ARM being painted. */
typedef struct ArTextureData {
  uint32_t structSize;      /**< sizeof(ArTextureData) */
  uint32_t width, height;   /**< [2, 8192] each */
  uint32_t channels;        /**< 1..4 */
  const float* pixels;      /**< row-major, top row first, `channels` floats per texel; finite (else AR_ERROR_INVALID_ARGUMENT), clamped to [0,1] */
} ArTextureData;
#define AR_TEXTURE_DATA_INIT {sizeof(ArTextureData), 0, 0, 0, 0}

/** The name ArStyleParams::arm takes after arSetViewArmData. Pass it as `arm` to
 *  arSetViewParams to keep the texels from memory while changing other style fields; any
 *  other name loads that ARM instead. */
#define AR_ARM_FROM_MEMORY "<memory>"

/** Replaces the view's ARM with these pixels (copied), exactly as if a PNG holding them had
 *  been named in ArStyleParams::arm; same rule: the GPU must have finished every recording of
 *  the view. The style params' `arm` read back afterwards (if there is a getter) names it
 *  "<memory>" (AR_ARM_FROM_MEMORY). Refused with AR_ERROR_INVALID_ARGUMENT, the view
 *  unchanged: NULL, a size outside [2, 8192], channels outside 1..4, pixels NULL or holding a
 *  non-finite value. Orientation: SPEC section 9 (column = k1 from −1 left to +1 right, row =
 *  k2 from +1 top to −1 bottom); relief r = the first channel. */
AR_API ArResult arSetViewArmData(ArView view, const ArTextureData* arm);

/** A host image the module reads or writes during one arRecordView. `current*` is the state
 *  the image is in when the recorded commands start (what last touched it, and how);
 *  `final*` is the state the module leaves it in (the host's next use). */
typedef struct ArImage {
  VkImage image;
  VkImageView view;                     /**< needed for G-buffer inputs (sampled); may be 0 for outputs */
  VkFormat format;
  VkImageUsageFlags usage;              /**< what it was created with */
  uint32_t width, height;
  VkImageLayout currentLayout;
  VkPipelineStageFlags2 currentStages;
  VkAccessFlags2 currentAccess;
  VkImageLayout finalLayout;
  VkPipelineStageFlags2 finalStages;
  VkAccessFlags2 finalAccess;
} ArImage;

/** A host G-buffer (AR_GBUFFER_HOST), the layout of docs/INTEGRATION.md:
 *  normal    (n.x, n.y, n.z, m): camera-space unit normal, back-face flipped, m ∈ {0, 1};
 *  curvature (k1, k2, depth, m): raw curvatures (back-face rule applied), linear depth −z.
 *  Formats R32G32B32A32_SFLOAT or R16G16B16A16_SFLOAT, SAMPLED usage, the view's size. */
typedef struct ArGBuffer {
  ArImage normal;
  ArImage curvature;
} ArGBuffer;

/** One result written into a host image: same size as the view, a colour format the
 *  device can blit into (VK_FORMAT_FEATURE_BLIT_DST_BIT), TRANSFER_DST usage. Values are
 *  converted as vkCmdBlitImage does (sRGB formats are encoded; UNORM clamps). */
typedef struct ArOutputImage {
  ArOutput output;
  ArImage image;
} ArOutputImage;

typedef struct ArRecordInfo {
  uint32_t structSize;                  /**< sizeof(ArRecordInfo) */
  uint64_t frameIndex;                  /**< increases by one per recording of this view */
  const ArGBuffer* gbuffer;             /**< AR_GBUFFER_HOST: required; else NULL */
  const ArOutputImage* outputs;
  uint32_t outputCount;
} ArRecordInfo;
#define AR_RECORD_INFO_INIT {sizeof(ArRecordInfo), 0, 0, 0, 0}

/** Records pending uploads, the G-buffer (or the import of the host's), the descriptor, the
 *  styles and the copies into the host's output images into `cmd`, which must be recording
 *  (primary, queue family of the context, outside a render pass). Never submits.
 *  After it returns the host must rebind its own pipeline, descriptor sets, push constants,
 *  viewport/scissor and vertex/index buffers: the module binds its own. The recording of
 *  frameIndex − maxFramesInFlight must have completed on the GPU. */
AR_API ArResult arRecordView(ArView view, VkCommandBuffer cmd, const ArRecordInfo* info);

/** Memory a view holds. */
typedef struct ArMemoryInfo {
  uint32_t structSize;                  /**< sizeof(ArMemoryInfo) */
  uint64_t persistentBytes;             /**< images kept across frames (outputs, G-buffer copies) */
  uint64_t transientBytes;              /**< aliased intermediates (the graph's shared blocks) */
  uint64_t unaliasedTransientBytes;     /**< what the transients would take without aliasing */
  uint32_t descriptorSets;              /**< descriptor sets allocated for the current graph */
  uint32_t descriptorPools;
  uint32_t passes;                      /**< live passes of the compiled graph */
} ArMemoryInfo;
AR_API ArResult arGetViewMemory(ArView view, ArMemoryInfo* info);

/** GPU time of one pass of the view's frame graph, in execution order. */
typedef struct ArPassTiming {
  const char* name;          /**< the pass's name (valid until the view is destroyed or resized) */
  double milliseconds;       /**< GPU time between the pass's timestamps */
} ArPassTiming;
/** Per-pass GPU times of the recording with `frameIndex`, whose GPU work the host knows has
 *  completed (it waited on its fence) and which is one of the last maxFramesInFlight
 *  recordings. `*count` in: capacity of `timings` (may be 0 with timings NULL to query the
 *  count); out: passes written / available (with timings NULL: available; else written, at
 *  most the capacity). AR_ERROR_INVALID_STATE when that recording's results are not (or no
 *  longer) available, or the device has no timestamps. Each recording resets and writes its
 *  own query range (slot frameIndex % maxFramesInFlight) inside the recorded command buffer;
 *  results are read without waiting. A resize drops every earlier recording's results. */
AR_API ArResult arGetViewPassTimings(ArView view, uint64_t frameIndex, ArPassTiming* timings, uint32_t* count);

/* ---------------------------------------------------------------------------------------
 * Deformers: curvature recomputed on the GPU every frame for meshes the host deforms
 * ------------------------------------------------------------------------------------- */

/** A deformer keeps a mesh's topology, welding and seam maps (from its ArMesh, the rest pose)
 *  and, each frame, takes the host's deformed vertex positions (its own skinning output) and
 *  records Rusinkiewicz's estimator on them as compute passes: vertex normals recomputed
 *  (angle-weighted), per-face fits, per-vertex gathers without atomics, k1 ≥ k2. The results
 *  land in buffers the host binds as vertex attributes (arGetDeformerOutputs). */
typedef struct ArDeformerCreateInfo {
  uint32_t structSize;                  /**< sizeof(ArDeformerCreateInfo) */
  ArMesh mesh;                          /**< the rest pose: its vertex order is the positions' order */
  uint32_t maxFramesInFlight;           /**< 0 = 3, at most 8 */
} ArDeformerCreateInfo;
#define AR_DEFORMER_CREATE_INFO_INIT {sizeof(ArDeformerCreateInfo), 0, 0}

/** The host's deformed positions for one recording: three floats per vertex of the mesh at
 *  offset + i·stride bytes (offset and stride multiples of 4, stride ≥ 12). The buffer needs
 *  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT; current* is what last wrote it (e.g. the host's
 *  skinning dispatch: COMPUTE_SHADER, SHADER_STORAGE_WRITE). */
typedef struct ArVertexPositions {
  VkBuffer buffer;
  VkDeviceSize offset;
  VkDeviceSize stride;
  VkFormat format;                      /**< VK_FORMAT_R32G32B32_SFLOAT */
  VkBufferUsageFlags usage;             /**< what the buffer was created with */
  VkPipelineStageFlags2 currentStages;
  VkAccessFlags2 currentAccess;
} ArVertexPositions;

/** Where the results are (valid until arDestroyDeformer). After arRecordDeformer they are
 *  visible to vertex input, shader reads and transfers later in the command buffer. */
typedef struct ArDeformerOutputs {
  uint32_t structSize;                  /**< set by the caller: sizeof(ArDeformerOutputs) */
  VkBuffer curvatures;                  /**< (k1, k2) VK_FORMAT_R32G32_SFLOAT per vertex, tight */
  VkDeviceSize curvatureStride;         /**< 8 */
  VkBuffer vertices;                    /**< per vertex: position xyz, recomputed unit normal xyz, k1, k2 (float) */
  VkDeviceSize vertexStride;            /**< 32 */
  uint32_t vertexCount;
} ArDeformerOutputs;

AR_API ArResult arCreateDeformer(ArContext context, const ArDeformerCreateInfo* info, ArDeformer* deformer);
/** The GPU must have finished every recording of the deformer. NULL: no-op. */
AR_API void arDestroyDeformer(ArDeformer deformer);
/** Records the curvature passes on `positions` into `cmd` (recording, outside a render pass).
 *  The recording of maxFramesInFlight calls earlier must have completed. Never submits. */
AR_API ArResult arRecordDeformer(ArDeformer deformer, VkCommandBuffer cmd, const ArVertexPositions* positions);
AR_API ArResult arGetDeformerOutputs(ArDeformer deformer, ArDeformerOutputs* outputs);

#ifdef __cplusplus
}
#endif

#endif /* APPARENT_RELIEF_H */
