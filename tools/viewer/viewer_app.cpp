#include "viewer_app.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <imgui.h>
#include <backends/imgui_impl_vulkan.h>

#include "apparent_relief/apparent_relief.h"
// This unit calls Vulkan through the loader's prototypes. The module's C++ headers include
// volk.h (which refuses such a unit) only for VkResult, which vulkan_core.h already gave:
// its include guard is set around them (animated_gbuffer.hpp does the same).
#ifndef VOLK_H_
#define VOLK_H_
#define ARV_SKIPPED_VOLK
#endif
#include "engine/anim/gltf_animation.hpp"
#include "engine/image/image_io.hpp"
#include "engine/scene/default_scene.hpp"
#include "engine/styles/textures.hpp"
#include "arm_canvas.hpp"
#ifdef ARV_SKIPPED_VOLK
#undef VOLK_H_
#undef ARV_SKIPPED_VOLK
#endif

#include "animated_gbuffer.hpp"
#include "composite.hpp"
#include "input_script.hpp"
#include "orbit_camera.hpp"
#include "viewer_vk.hpp"

namespace arview {

namespace {

using Clock = std::chrono::steady_clock;
constexpr uint32_t kSlots = 2;  // frames in flight
constexpr uint32_t kMeshLevels = 6;  // multi-scale normal levels for the exaggerated style

const char* kStyleNames[] = {"cel", "cartoon", "minimal", "exaggerated", "descriptor"};
constexpr int kStyleCount = 5;

// What the image area shows: the chosen style, or one intermediate channel.
struct ChannelInfo {
  const char* name;
  ArOutput output;
  int mode;        // composite mode: 0 colour, 1 signed, 2 unsigned, 3 two-vector
  int component;
  bool coverage;   // alpha is coverage
};
const ChannelInfo kChannels[] = {
    {"style", AR_OUTPUT_CEL, 0, 0, false},
    {"k1", AR_OUTPUT_CURVATURE, 1, 0, true},
    {"k2", AR_OUTPUT_CURVATURE, 1, 1, true},
    {"k1*", AR_OUTPUT_SMOOTHED_CURVATURE, 1, 0, false},
    {"k2*", AR_OUTPUT_SMOOTHED_CURVATURE, 1, 1, false},
    {"lambda", AR_OUTPUT_LAMBDA, 2, 0, false},
    {"L", AR_OUTPUT_L, 2, 0, false},
    {"S", AR_OUTPUT_S, 3, 0, false},
    {"sigma", AR_OUTPUT_SIGMA, 2, 0, false},
    {"relief", AR_OUTPUT_RELIEF, 2, 0, false},
};
constexpr int kChannelCount = int(sizeof kChannels / sizeof kChannels[0]);

void section(const char* title) {
  ImGui::Spacing();
  ImGui::Separator();
  ImGui::TextUnformatted(title);
}

int styleIndex(const std::string& s) {
  for (int i = 0; i < kStyleCount; ++i)
    if (s == kStyleNames[i]) return i;
  return -1;
}
int channelIndex(const std::string& s) {
  for (int i = 0; i < kChannelCount; ++i)
    if (s == kChannels[i].name) return i;
  return -1;
}

// Everything that needs a new ArView when it changes (arSetViewParams refuses these).
struct ViewKey {
  int style = 0;
  int channel = 0;
  float sigma = 2.0f;
  ArLodMode lod = AR_LOD_OFF;
  int scales = 4;
  float sigmaMin = 1.0f, sigmaMax = 8.0f;
  uint32_t levels = 6;
  bool operator==(const ViewKey&) const = default;
};

// A finished worker job: new module objects to swap in, or an error.
struct JobResult {
  std::string error;
  bool newMesh = false;
  ArMesh mesh = nullptr;
  std::unique_ptr<AnimatedGBuffer> anim;
  ArMeshInfo info{};
  std::string path;
  ArView view = nullptr;
  ViewKey key;
  uint32_t width = 0, height = 0;
  double seconds = 0.0;
};

struct FrameSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkSemaphore acquired = VK_NULL_HANDLE;
  HostBuffer probe;           // the S texel under the cursor
  bool probePending = false;
  bool submitted = false;
  bool recordedView = false;  // the module recorded into this slot (timings exist)
  uint64_t frameIndex = 0;
  double cpuRecordMs = 0.0;
};

void checkAr(ArResult r, ArContext ctx, const char* what) {
  if (r == AR_SUCCESS) return;
  const char* last = ctx ? arGetLastError(ctx) : "";
  throw ViewerError{std::string(what) + ": " + (last && *last ? last : arResultString(r))};
}

std::string arError(ArResult r, ArContext ctx) {
  const char* last = ctx ? arGetLastError(ctx) : "";
  return last && *last ? last : arResultString(r);
}

class Viewer {
public:
  explicit Viewer(const ViewerOptions& o) : opt_(o) {}
  ~Viewer() { shutdown(); }
  int run();

private:
  // setup / teardown
  void createWindow();
  void createModule();
  void initImGui();
  void shutdown();
  void recreateSwapchain();
  void resizeTargets();
  // jobs
  ViewKey wantedKey() const;
  void startJob(std::optional<std::string> meshPath);
  void finishJob();
  // frames
  void applyEvents();
  void applyEvent(const InputEvent& e);
  void handleSet(const std::string& name, const std::string& value);
  void frame();
  void recordModule(FrameSlot& slot, VkCommandBuffer cmd);
  void readSlot(FrameSlot& slot);
  void writeScreenshot(const std::string& path, const HostBuffer& buf, VkExtent2D extent);
  // UI
  void buildUi();
  void armPanel();
  void viewportInput();
  void uploadArmIfChanged();
  glm::vec2 anchorToWindow(Anchor a, double x, double y) const;

  ViewerOptions opt_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<VulkanHost> host_;
  std::unique_ptr<Swapchain> swap_;
  std::unique_ptr<Composite> composite_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkDescriptorPool imguiPool_ = VK_NULL_HANDLE;
  bool imguiReady_ = false;
  FrameSlot slots_[kSlots];
  uint64_t frameCounter_ = 0;   // frames submitted
  uint64_t viewFrame_ = 0;      // recordings of the current view
  bool swapchainValid_ = false;
  bool iconified_ = false;
  bool zeroSize_ = false;       // a scripted `resize 0 0`
  bool loseDevice_ = false;

  // module
  ArContext ctx_ = nullptr;
  ArMesh mesh_ = nullptr;
  std::unique_ptr<AnimatedGBuffer> anim_;
  ArView view_ = nullptr;
  ArMeshInfo meshInfo_{};
  std::string meshPath_;
  ViewKey viewKey_;
  ArDescriptorParams desc_{};
  ArStyleParams style_{};
  std::string armName_, xtoonName_, lastGoodXToon_;
  bool paramsDirty_ = true;
  bool styleDirty_ = false;
  bool armInMemory_ = false;  // the view's ARM came from the canvas (AR_ARM_FROM_MEMORY)

  // images the module writes
  OwnedImage display_, sImage_;
  bool displayWritten_ = false, sWritten_ = false;

  // worker
  std::future<JobResult> job_;
  bool jobBusy_ = false;
  std::string status_ = "starting";
  Clock::time_point jobStart_;

  // state
  OrbitCamera camera_;
  int channel_ = 0;
  int style_i_ = 0;
  float channelRange_ = 1.0f;
  bool focusFollows_ = true;
  glm::vec2 cursor_{-1.0f};
  bool buttons_[3] = {false, false, false};
  bool showUi_ = true;
  bool probeValid_ = false;
  glm::vec2 probeS_{0.0f};
  glm::vec2 armMin_{0.0f};
  float armSize_ = 256.0f;
  std::optional<ArmCanvas> canvas_;
  Brush brush_;
  uint64_t uploadedArmRevision_ = ~0ull;
  bool painting_ = false;
  char armPath_[512] = "arm.png";
  char openPath_[512] = "";
  char xtoonPath_[512] = "";
  // animation
  int animation_ = 0;
  double animTime_ = 0.0;
  bool playing_ = true;

  // clock and events
  bool scripted_ = false;
  std::deque<InputEvent> script_;
  std::deque<InputEvent> events_;
  double clock_ = 0.0;
  int readyFrames_ = 0;
  bool quit_ = false;
  std::vector<std::string> screenshotQueue_;
  double cpuFrameMs_ = 0.0;
  Clock::time_point lastFrame_ = Clock::now();
  std::vector<ArPassTiming> timings_;
  double gpuTotalMs_ = 0.0;
  int exitCode_ = 0;
};

// ------------------------------------------------------------------------------ setup

void Viewer::createWindow() {
  if (!glfwInit()) throw ViewerError{"cannot open a window: glfwInit failed (no display? set DISPLAY or run under xvfb-run)"};
  if (!glfwVulkanSupported()) throw ViewerError{"GLFW finds no Vulkan loader"};
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  window_ = glfwCreateWindow(opt_.width, opt_.height, "ar-view", nullptr, nullptr);
  if (!window_) throw ViewerError{"glfwCreateWindow failed"};
  glfwSetWindowUserPointer(window_, this);
  // Window events go into the queue; a scripted run takes its input from the script only.
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (v->scripted_) return;
    InputEvent e;
    e.type = EventType::MouseMove;
    e.x = x, e.y = y;
    v->events_.push_back(e);
  });
  glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (v->scripted_ || button > 2) return;
    InputEvent e;
    e.type = action == GLFW_PRESS ? EventType::MouseDown : EventType::MouseUp;
    e.button = button;
    v->events_.push_back(e);
  });
  glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (v->scripted_) return;
    InputEvent e;
    e.type = EventType::Scroll;
    e.y = dy;
    v->events_.push_back(e);
  });
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (v->scripted_ || key < 0 || action == GLFW_REPEAT) return;
    InputEvent e;
    e.type = EventType::Key;
    e.key = key;
    e.press = action == GLFW_PRESS;
    e.ctrl = mods & GLFW_MOD_CONTROL;
    e.shift = mods & GLFW_MOD_SHIFT;
    v->events_.push_back(e);
  });
  glfwSetCharCallback(window_, [](GLFWwindow* w, unsigned cp) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (v->scripted_) return;
    InputEvent e;
    e.type = EventType::Char;
    e.codepoint = cp;
    v->events_.push_back(e);
  });
  glfwSetDropCallback(window_, [](GLFWwindow* w, int count, const char** paths) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (count < 1) return;
    InputEvent e;
    e.type = EventType::Drop;
    e.text = paths[0];
    v->events_.push_back(e);
  });
  glfwSetWindowIconifyCallback(window_, [](GLFWwindow* w, int iconified) {
    static_cast<Viewer*>(glfwGetWindowUserPointer(w))->iconified_ = iconified != 0;
  });
}

void Viewer::createModule() {
  ArContextCreateInfo ci = AR_CONTEXT_CREATE_INFO_INIT;
  ci.instance = host_->instance;
  ci.physicalDevice = host_->physical;
  ci.device = host_->device;
  ci.queueFamilyIndex = host_->family;
  ci.getInstanceProcAddr = &vkGetInstanceProcAddr;
  ci.getDeviceProcAddr = &vkGetDeviceProcAddr;
  // Messages arrive from the worker thread too: stderr only (fprintf is thread-safe).
  ci.messageCallback = [](ArMessageSeverity severity, const char* message, void*) {
    if (severity >= AR_MESSAGE_SEVERITY_WARNING) std::fprintf(stderr, "ar-view: [apparent_relief] %s\n", message);
  };
  ci.messageUserData = nullptr;
  checkAr(arCreateContext(&ci, &ctx_), nullptr, "arCreateContext");
  arDefaultDescriptorParams(&desc_);
  arDefaultStyleParams(&style_);
  armName_ = opt_.arm.empty() ? style_.arm : opt_.arm;
  xtoonName_ = opt_.xtoon.empty() ? style_.xtoon : opt_.xtoon;
  lastGoodXToon_ = style_.xtoon;
  style_.arm = armName_.c_str();
  style_.xtoon = xtoonName_.c_str();
  auto canvas = ArmCanvas::load(armName_);
  if (!canvas) throw ViewerError{"--arm " + armName_ + ": " + canvas.error().message};
  canvas_ = std::move(*canvas);
  uploadedArmRevision_ = canvas_->revision();  // the view loads the same ARM by name
}

void Viewer::initImGui() {
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed; a scripted run must not depend on a saved one
  io.KeyMap[ImGuiKey_Tab] = GLFW_KEY_TAB;
  io.KeyMap[ImGuiKey_LeftArrow] = GLFW_KEY_LEFT;
  io.KeyMap[ImGuiKey_RightArrow] = GLFW_KEY_RIGHT;
  io.KeyMap[ImGuiKey_UpArrow] = GLFW_KEY_UP;
  io.KeyMap[ImGuiKey_DownArrow] = GLFW_KEY_DOWN;
  io.KeyMap[ImGuiKey_Backspace] = GLFW_KEY_BACKSPACE;
  io.KeyMap[ImGuiKey_Delete] = GLFW_KEY_DELETE;
  io.KeyMap[ImGuiKey_Enter] = GLFW_KEY_ENTER;
  io.KeyMap[ImGuiKey_Escape] = GLFW_KEY_ESCAPE;
  io.KeyMap[ImGuiKey_Home] = GLFW_KEY_HOME;
  io.KeyMap[ImGuiKey_End] = GLFW_KEY_END;
  io.KeyMap[ImGuiKey_A] = GLFW_KEY_A;
  io.KeyMap[ImGuiKey_C] = GLFW_KEY_C;
  io.KeyMap[ImGuiKey_V] = GLFW_KEY_V;
  io.KeyMap[ImGuiKey_X] = GLFW_KEY_X;
  io.KeyMap[ImGuiKey_Y] = GLFW_KEY_Y;
  io.KeyMap[ImGuiKey_Z] = GLFW_KEY_Z;
  ImGui::StyleColorsDark();

  VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pci.maxSets = 16;
  pci.poolSizeCount = 1;
  pci.pPoolSizes = sizes;
  ARV_CHECK(vkCreateDescriptorPool(host_->device, &pci, nullptr, &imguiPool_));
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = host_->instance;
  info.PhysicalDevice = host_->physical;
  info.Device = host_->device;
  info.QueueFamily = host_->family;
  info.Queue = host_->queue;
  info.DescriptorPool = imguiPool_;
  info.MinImageCount = swap_->minImageCount;
  info.ImageCount = std::max<uint32_t>(uint32_t(swap_->images.size()), swap_->minImageCount);
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  if (!ImGui_ImplVulkan_Init(&info, swap_->renderPass)) throw ViewerError{"ImGui_ImplVulkan_Init failed"};
  imguiReady_ = true;
  // The font atlas: the viewer is the host, it may submit (the module never does).
  VkCommandBuffer cmd = slots_[0].cmd;
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  ARV_CHECK(vkBeginCommandBuffer(cmd, &begin));
  ImGui_ImplVulkan_CreateFontsTexture(cmd);
  ARV_CHECK(vkEndCommandBuffer(cmd));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  ARV_CHECK(vkQueueSubmit(host_->queue, 1, &si, VK_NULL_HANDLE));
  ARV_CHECK(vkQueueWaitIdle(host_->queue));
  ImGui_ImplVulkan_DestroyFontUploadObjects();
}

void Viewer::shutdown() {
  if (job_.valid()) {
    JobResult r = job_.get();  // let the worker finish before the context goes
    if (r.view) arDestroyView(r.view);
    r.anim.reset();
    if (r.newMesh && r.mesh) arDestroyMesh(r.mesh);
  }
  if (host_ && host_->device) vkDeviceWaitIdle(host_->device);
  if (view_) arDestroyView(view_);
  view_ = nullptr;
  if (mesh_ && !anim_) arDestroyMesh(mesh_);  // an animated mesh belongs to its AnimatedGBuffer
  mesh_ = nullptr;
  anim_.reset();
  if (ctx_) {
    arDestroyContext(ctx_);
    ctx_ = nullptr;
  }
  if (imguiReady_) {
    ImGui_ImplVulkan_Shutdown();
    imguiReady_ = false;
  }
  if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
  display_.destroy();
  sImage_.destroy();
  composite_.reset();
  if (host_) {
    for (FrameSlot& s : slots_) {
      s.probe.destroy();
      if (s.fence) vkDestroyFence(host_->device, s.fence, nullptr);
      if (s.acquired) vkDestroySemaphore(host_->device, s.acquired, nullptr);
      s.fence = VK_NULL_HANDLE;
      s.acquired = VK_NULL_HANDLE;
    }
    if (pool_) vkDestroyCommandPool(host_->device, pool_, nullptr);
    if (imguiPool_) vkDestroyDescriptorPool(host_->device, imguiPool_, nullptr);
    pool_ = VK_NULL_HANDLE;
    imguiPool_ = VK_NULL_HANDLE;
  }
  swap_.reset();
  host_.reset();
  if (window_) glfwDestroyWindow(window_);
  window_ = nullptr;
  glfwTerminate();
}


void Viewer::recreateSwapchain() {
  ARV_CHECK(vkDeviceWaitIdle(host_->device));
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  if (zeroSize_) w = h = 0;
  swapchainValid_ = swap_->recreate(uint32_t(std::max(w, 0)), uint32_t(std::max(h, 0)));
  if (!swapchainValid_) return;  // minimised: nothing to draw into until the size comes back
  if (imguiReady_) ImGui_ImplVulkan_SetMinImageCount(swap_->minImageCount);
  resizeTargets();
}

// The module's output images follow the swapchain's size; the view is resized with them.
void Viewer::resizeTargets() {
  const VkExtent2D e = swap_->extent;
  if (display_.image && display_.width == e.width && display_.height == e.height) return;
  display_.create(*host_, e.width, e.height, VK_FORMAT_R32G32B32A32_SFLOAT,
                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, true);
  sImage_.create(*host_, e.width, e.height, VK_FORMAT_R32G32B32A32_SFLOAT,
                 VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, false);
  displayWritten_ = sWritten_ = false;
  composite_->setImage(display_.view);
  if (view_ && !jobBusy_) {
    checkAr(arResizeView(view_, e.width, e.height), ctx_, "arResizeView");
    if (anim_) {
      auto r = anim_->resize(e.width, e.height);
      if (!r) throw ViewerError{"animated G-buffer resize: " + r.error().message};
    }
  }
}

// ------------------------------------------------------------------------------ jobs

// The view the current parameters ask for; σ is free under LOD, M and σmin/σmax without it.
ViewKey Viewer::wantedKey() const {
  ViewKey key = viewKey_;
  key.style = style_i_;
  key.channel = channel_;
  key.sigma = desc_.sigma;
  key.lod = desc_.lod;
  key.scales = desc_.scales;
  key.sigmaMin = desc_.sigmaMin;
  key.sigmaMax = desc_.sigmaMax;
  key.levels = style_.levels;
  if (desc_.lod != AR_LOD_OFF) key.sigma = viewKey_.sigma;
  else key.scales = viewKey_.scales, key.sigmaMin = viewKey_.sigmaMin, key.sigmaMax = viewKey_.sigmaMax;
  return key;
}

// The style a view draws: exaggerated needs multi-scale normals, which a host G-buffer (the
// animated path) lacks, so cel stands in.
int shownStyle(int style, bool animated) { return animated && style == 3 ? 0 : style; }

// Loads a mesh (when given a path; "" = the built-in default scene) and creates the view for
// the current ViewKey on the worker thread. The main thread makes no module call meanwhile.
void Viewer::startJob(std::optional<std::string> meshPath) {
  if (jobBusy_) return;
  const ViewKey key = wantedKey();
  const ArDescriptorParams desc = desc_;
  const std::string arm = armName_, xtoon = xtoonName_;
  ArStyleParams style = style_;
  const uint32_t width = swapchainValid_ ? swap_->extent.width : uint32_t(opt_.width);
  const uint32_t height = swapchainValid_ ? swap_->extent.height : uint32_t(opt_.height);
  ArMesh currentMesh = mesh_;
  const bool currentAnimated = anim_ != nullptr;
  const ArMeshInfo currentInfo = meshInfo_;
  const std::string animationSelector = opt_.animation;
  DeviceRefs refs{host_->instance, host_->physical, host_->device, host_->family, &vkGetInstanceProcAddr};
  ArContext ctx = ctx_;
  status_ = meshPath ? "loading " + (meshPath->empty() ? std::string("the default scene") : *meshPath)
                     : std::string("compiling the view");
  jobStart_ = Clock::now();
  jobBusy_ = true;
  job_ = std::async(std::launch::async, [=]() mutable {
    JobResult r;
    r.key = key;
    r.width = width;
    r.height = height;
    const auto t0 = Clock::now();
    ArMesh mesh = currentMesh;
    bool animated = currentAnimated;
    r.info = currentInfo;
    if (meshPath) {
      r.newMesh = true;
      r.path = *meshPath;
      ArResult res = AR_SUCCESS;
      animated = false;
      if (!meshPath->empty() && ar::isGltfPath(*meshPath)) {
        // An animated glTF: the viewer draws its own G-buffer from the deformer's output.
        auto asset = ar::loadAnimatedGltf(*meshPath);
        if (asset && !asset->animations().empty()) {
          auto ag = AnimatedGBuffer::create(ctx, refs, *meshPath, kSlots);
          if (!ag) {
            r.error = ag.error().message;
            return r;
          }
          r.anim = std::move(*ag);
          mesh = r.anim->mesh();
          animated = true;
        }
      }
      if (!animated) {
        if (meshPath->empty()) {
          const ar::Mesh scene = ar::defaultSceneGeometry(0.6f);
          ArMeshCreateInfo mi = AR_MESH_CREATE_INFO_INIT;
          mi.positions = &scene.positions[0].x;
          mi.vertexCount = uint32_t(scene.positions.size());
          mi.indices = scene.indices.data();
          mi.indexCount = uint32_t(scene.indices.size());
          mi.multiScaleLevels = kMeshLevels;
          mi.name = "default scene";
          res = arCreateMesh(ctx, &mi, &mesh);
        } else {
          ArMeshFileInfo fi = AR_MESH_FILE_INFO_INIT;
          fi.path = meshPath->c_str();
          fi.multiScaleLevels = kMeshLevels;
          res = arCreateMeshFromFile(ctx, &fi, &mesh);
        }
        if (res != AR_SUCCESS) {
          r.error = arError(res, ctx);
          return r;
        }
      }
      r.mesh = mesh;
      r.info.structSize = sizeof r.info;
      arGetMeshInfo(mesh, &r.info);
    }
    ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
    vi.width = width;
    vi.height = height;
    vi.gbufferSource = animated ? AR_GBUFFER_HOST : AR_GBUFFER_MESH;
    vi.mesh = mesh;
    const int styleI = shownStyle(key.style, animated);
    vi.styles = 1u << styleI;
    vi.outputs = (1u << AR_OUTPUT_S) | (1u << styleI);
    if (key.channel > 0) vi.outputs |= 1u << kChannels[key.channel].output;
    vi.descriptor = &desc;
    style.arm = arm.c_str();
    style.xtoon = xtoon.c_str();
    vi.style = &style;
    vi.maxFramesInFlight = kSlots;
    ArView view = nullptr;
    const ArResult res = arCreateView(ctx, &vi, &view);
    if (res != AR_SUCCESS) {
      r.error = arError(res, ctx);
      return r;
    }
    if (r.anim) {
      auto rz = r.anim->resize(width, height);
      if (!rz) {
        arDestroyView(view);
        r.error = rz.error().message;
        return r;
      }
    }
    r.view = view;
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
  });
}

void Viewer::finishJob() {
  if (!jobBusy_ || job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  JobResult r = job_.get();
  jobBusy_ = false;
  if (!r.error.empty()) {
    status_ = "error: " + r.error;
    std::fprintf(stderr, "ar-view: %s\n", r.error.c_str());
    if (r.newMesh && r.mesh && !r.anim) arDestroyMesh(r.mesh);
    if (!view_ && !r.newMesh) quit_ = true;
    if (!view_ && r.newMesh && mesh_ == nullptr) {
      exitCode_ = 1;
      quit_ = true;  // nothing to show: the first mesh failed
    }
    return;
  }
  ARV_CHECK(vkDeviceWaitIdle(host_->device));  // the old view's recordings must be done
  if (view_) arDestroyView(view_);
  view_ = r.view;
  viewFrame_ = 0;
  viewKey_ = r.key;
  for (FrameSlot& s : slots_) s.recordedView = false;
  if (r.newMesh) {
    if (mesh_ && !anim_) arDestroyMesh(mesh_);
    anim_ = std::move(r.anim);
    mesh_ = r.mesh;
    meshInfo_ = r.info;
    meshPath_ = r.path;
    const glm::vec3 lo = glm::make_vec3(meshInfo_.boundsMin), hi = glm::make_vec3(meshInfo_.boundsMax);
    const float aspect = swapchainValid_ ? float(swap_->extent.width) / float(swap_->extent.height) : 1.0f;
    camera_.frame(0.5f * (lo + hi), 0.5f * glm::length(hi - lo), aspect);
    channelRange_ = std::max(meshInfo_.autoAlpha, 1e-6f);
    animTime_ = 0.0;
  }
  paramsDirty_ = true;
  armInMemory_ = false;
  uploadedArmRevision_ = ~0ull;  // the new view starts from the ARM's name: send the canvas
  displayWritten_ = sWritten_ = false;
  status_ = (r.newMesh ? "loaded " + std::string(r.path.empty() ? "default scene" : r.path) : std::string("view rebuilt")) +
            " in " + std::to_string(int(r.seconds * 1000.0)) + " ms";
  std::printf("ar-view: %s\n", status_.c_str());
  std::fflush(stdout);
  if (swapchainValid_ && (swap_->extent.width != r.width || swap_->extent.height != r.height)) {
    resizeTargets();
    checkAr(arResizeView(view_, swap_->extent.width, swap_->extent.height), ctx_, "arResizeView");
    if (anim_) {
      auto rz = anim_->resize(swap_->extent.width, swap_->extent.height);
      if (!rz) throw ViewerError{"animated G-buffer resize: " + rz.error().message};
    }
  }
}

// ------------------------------------------------------------------------------ events

glm::vec2 Viewer::anchorToWindow(Anchor a, double x, double y) const {
  int w = 0, h = 0;
  glfwGetWindowSize(window_, &w, &h);
  switch (a) {
    case Anchor::Arm: return armMin_ + glm::vec2(float(x), float(y)) * armSize_;
    case Anchor::View: return glm::vec2(float(x) * float(w), float(y) * float(h));
    case Anchor::Window: break;
  }
  return glm::vec2(float(x), float(y));
}

// Moves due events (the script's, by the viewer clock, and the window's) into ImGui's input
// state and the viewer's. A button that changes twice within one frame waits for the next
// one, so that ImGui (which samples button state once per frame) sees every click.
void Viewer::applyEvents() {
  // The script waits while a mesh loads or a view compiles: its times count drawn frames.
  while (view_ && !jobBusy_ && !script_.empty() && script_.front().time <= clock_ + 1e-9) {
    events_.push_back(script_.front());
    script_.pop_front();
  }
  bool changed[3] = {false, false, false};
  ImGuiIO& io = ImGui::GetIO();
  io.MouseWheel = 0.0f;
  while (!events_.empty()) {
    const InputEvent e = events_.front();
    if ((e.type == EventType::MouseDown || e.type == EventType::MouseUp) && changed[e.button]) break;
    events_.pop_front();
    if (e.type == EventType::MouseDown || e.type == EventType::MouseUp) changed[e.button] = true;
    applyEvent(e);
    if (e.type == EventType::Key && e.press && scripted_) {
      // a scripted key is a press now and a release next frame
      InputEvent up = e;
      up.press = false;
      up.time = clock_;
      events_.push_front(up);
      break;
    }
    if (e.type == EventType::Quit || e.type == EventType::Screenshot) break;
  }
}

void Viewer::applyEvent(const InputEvent& e) {
  ImGuiIO& io = ImGui::GetIO();
  switch (e.type) {
    case EventType::MouseMove: {
      const glm::vec2 p = anchorToWindow(e.anchor, e.x, e.y);
      const glm::vec2 delta = cursor_.x < 0.0f ? glm::vec2(0.0f) : p - cursor_;
      cursor_ = p;
      io.MousePos = ImVec2(p.x, p.y);
      if (!io.WantCaptureMouse && !painting_) {
        int h = 0;
        glfwGetWindowSize(window_, nullptr, &h);
        if (buttons_[1] || buttons_[2] || (buttons_[0] && io.KeyShift)) camera_.pan(delta.x, delta.y, float(h));
        else if (buttons_[0]) camera_.orbit(delta.x, delta.y);
      }
      break;
    }
    case EventType::MouseDown:
    case EventType::MouseUp:
      buttons_[e.button] = e.type == EventType::MouseDown;
      io.MouseDown[e.button] = buttons_[e.button];
      break;
    case EventType::Scroll:
      io.MouseWheel += float(e.y);
      if (!io.WantCaptureMouse) camera_.zoom(float(e.y));
      break;
    case EventType::Char:
      io.AddInputCharacter(e.codepoint);
      break;
    case EventType::Key: {
      io.KeysDown[e.key & 511] = e.press;
      io.KeyCtrl = e.press && e.ctrl;
      io.KeyShift = e.press && e.shift;
      if (!e.press || io.WantCaptureKeyboard) break;
      if (e.key >= GLFW_KEY_1 && e.key <= GLFW_KEY_5) {
        style_i_ = e.key - GLFW_KEY_1;
        channel_ = 0;
      } else if (e.key == GLFW_KEY_C) {
        channel_ = (channel_ + (e.shift ? kChannelCount - 1 : 1)) % kChannelCount;
      } else if (e.key == GLFW_KEY_F) {
        desc_.lod = desc_.lod == AR_LOD_FOCUS ? AR_LOD_OFF : AR_LOD_FOCUS;
      } else if (e.key == GLFW_KEY_TAB) {
        showUi_ = !showUi_;
      } else if (e.key == GLFW_KEY_Z && e.ctrl && canvas_) {
        e.shift ? canvas_->redo() : canvas_->undo();
      } else if (e.key == GLFW_KEY_Y && e.ctrl && canvas_) {
        canvas_->redo();
      } else if (e.key == GLFW_KEY_SPACE) {
        playing_ = !playing_;
      } else if (e.key == GLFW_KEY_R) {
        const glm::vec3 lo = glm::make_vec3(meshInfo_.boundsMin), hi = glm::make_vec3(meshInfo_.boundsMax);
        camera_.frame(0.5f * (lo + hi), 0.5f * glm::length(hi - lo),
                      swapchainValid_ ? float(swap_->extent.width) / float(swap_->extent.height) : 1.0f);
      } else if (e.key == GLFW_KEY_ESCAPE) {
        quit_ = true;
      }
      break;
    }
    case EventType::Resize:
      if (e.x == 0 || e.y == 0) {
        zeroSize_ = true;  // X servers refuse a zero-size window: take the size a minimised one reports
      } else {
        zeroSize_ = false;
        glfwSetWindowSize(window_, int(e.x), int(e.y));
      }
      break;
    case EventType::Iconify:
      glfwIconifyWindow(window_);
      iconified_ = true;  // as the iconify callback reports under a window manager
      break;
    case EventType::Restore:
      glfwRestoreWindow(window_);
      iconified_ = false;
      break;
    case EventType::Drop:
      std::snprintf(openPath_, sizeof openPath_, "%s", e.text.c_str());
      startJob(e.text);
      break;
    case EventType::Set:
      handleSet(e.text, e.value);
      break;
    case EventType::Screenshot:
      screenshotQueue_.push_back(e.text);
      break;
    case EventType::LoseDevice:
      loseDevice_ = true;
      break;
    case EventType::Quit:
      quit_ = true;
      break;
  }
}

// `set NAME VALUE` of a script: the same state the control panel edits.
void Viewer::handleSet(const std::string& name, const std::string& value) {
  auto num = [&]() -> float {
    try {
      return std::stof(value);
    } catch (...) {
      throw ViewerError{"set " + name + ": '" + value + "' is not a number"};
    }
  };
  if (name == "style") {
    const int s = styleIndex(value);
    if (s < 0) throw ViewerError{"set style: unknown style '" + value + "'"};
    style_i_ = s;
  } else if (name == "channel") {
    const int c = channelIndex(value);
    if (c < 0) throw ViewerError{"set channel: unknown channel '" + value + "'"};
    channel_ = c;
  } else if (name == "lod") {
    if (value == "off") desc_.lod = AR_LOD_OFF;
    else if (value == "depth") desc_.lod = AR_LOD_DEPTH;
    else if (value == "focus") desc_.lod = AR_LOD_FOCUS;
    else throw ViewerError{"set lod: off, depth or focus"};
  } else if (name == "sigma") desc_.sigma = num();
  else if (name == "sigmaMin") desc_.sigmaMin = num();
  else if (name == "sigmaMax") desc_.sigmaMax = num();
  else if (name == "focusRadius") desc_.focusRadius = num();
  else if (name == "alpha") desc_.alpha = num();
  else if (name == "beta") desc_.beta = num();
  else if (name == "brush.value") brush_.value = num();
  else if (name == "brush.radius") brush_.radius = num();
  else if (name == "brush.hardness") brush_.hardness = num();
  else if (name == "focusFollows") focusFollows_ = num() != 0.0f;
  else if (name == "time") {
    animTime_ = num();
    playing_ = false;
  } else if (name == "arm.save") {
    if (auto r = canvas_->savePng16(value); !r) throw ViewerError{"arm.save: " + r.error().message};
  } else if (name == "arm.load") {
    auto c = ArmCanvas::load(value);
    if (!c) throw ViewerError{"arm.load: " + c.error().message};
    canvas_ = std::move(*c);
    uploadedArmRevision_ = ~0ull;
  } else if (name == "light") {
    float l[3];
    if (std::sscanf(value.c_str(), "%f %f %f", &l[0], &l[1], &l[2]) != 3) throw ViewerError{"set light: three numbers"};
    std::copy(l, l + 3, style_.light);
    styleDirty_ = true;
  } else {
    throw ViewerError{"set: unknown parameter '" + name + "'"};
  }
  paramsDirty_ = true;
}

// ------------------------------------------------------------------------------ frames

void Viewer::uploadArmIfChanged() {
  if (!canvas_ || canvas_->revision() == uploadedArmRevision_) return;
  // arSetViewArmData: the GPU must have finished every recording of the view.
  ARV_CHECK(vkQueueWaitIdle(host_->queue));
  ArTextureData td = AR_TEXTURE_DATA_INIT;
  td.width = canvas_->width();
  td.height = canvas_->height();
  td.channels = canvas_->channels();
  td.pixels = canvas_->pixels().data();
  checkAr(arSetViewArmData(view_, &td), ctx_, "arSetViewArmData");
  uploadedArmRevision_ = canvas_->revision();
  armInMemory_ = true;
}

// An output image of the viewer's for arRecordView: left by its last reader (`stages`, in
// `layout`) once written, UNDEFINED before; handed back in that same state.
ArImage hostOutput(const OwnedImage& img, VkExtent2D e, bool written, VkImageLayout layout, VkPipelineStageFlags2 stages,
                   VkAccessFlags2 access) {
  ArImage a{};
  a.image = img.image;
  a.format = img.format;
  a.usage = img.usage;
  a.width = e.width;
  a.height = e.height;
  a.currentLayout = written ? layout : VK_IMAGE_LAYOUT_UNDEFINED;
  a.currentStages = stages;
  a.currentAccess = VK_ACCESS_2_NONE;  // a read before: an execution dependency suffices
  a.finalLayout = layout;
  a.finalStages = stages;
  a.finalAccess = access;
  return a;
}

// Records the module's work for this frame: parameters, the animated G-buffer (if any), the
// view with the displayed output and S, and the copy of the S texel under the cursor.
void Viewer::recordModule(FrameSlot& slot, VkCommandBuffer cmd) {
  const auto t0 = Clock::now();
  const VkExtent2D e = swap_->extent;
  const float aspect = float(e.width) / float(e.height);
  ArCamera cam{sizeof(ArCamera), {}, {}};
  const glm::mat4 v = camera_.view(), p = camera_.projection(aspect);
  std::memcpy(cam.view, glm::value_ptr(v), sizeof cam.view);
  std::memcpy(cam.projection, glm::value_ptr(p), sizeof cam.projection);
  checkAr(arSetViewCamera(view_, &cam), ctx_, "arSetViewCamera");
  if (desc_.lod == AR_LOD_FOCUS && focusFollows_ && cursor_.x >= 0.0f) {
    const float sx = float(e.width) / std::max(ImGui::GetIO().DisplaySize.x, 1.0f);
    desc_.focusX = cursor_.x * sx;
    desc_.focusY = cursor_.y * sx;
    paramsDirty_ = true;
  }
  if (paramsDirty_) {
    const ArResult r = arSetViewParams(view_, &desc_, nullptr);
    if (r != AR_SUCCESS) status_ = "parameters refused: " + arError(r, ctx_);
    paramsDirty_ = false;
  }
  if (styleDirty_) {
    // A style update names the ARM and X-Toon textures; a new name loads (and uploads) it, so
    // the GPU must be done with the view, and the painted canvas is sent again afterwards.
    ARV_CHECK(vkQueueWaitIdle(host_->queue));
    style_.arm = armInMemory_ ? AR_ARM_FROM_MEMORY : armName_.c_str();
    style_.xtoon = xtoonName_.c_str();
    const ArResult r = arSetViewParams(view_, nullptr, &style_);
    style_.arm = armName_.c_str();
    if (r != AR_SUCCESS) {
      status_ = "style parameters refused: " + arError(r, ctx_);
      xtoonName_ = lastGoodXToon_;  // a bad texture path must not block every later update
    } else {
      lastGoodXToon_ = xtoonName_;
    }
    styleDirty_ = false;
  }
  uploadArmIfChanged();

  ArGBuffer gb{};
  if (anim_) {
    if (playing_ && !anim_->animations().empty()) {
      const auto& a = anim_->animations()[size_t(animation_)];
      const double len = std::max(a.end - a.start, 1e-6);
      animTime_ = std::fmod(animTime_, len);
    }
    const auto& anims = anim_->animations();
    const double t = anims.empty() ? 0.0 : anims[size_t(animation_)].start + animTime_;
    auto r = anim_->record(cmd, uint32_t(frameCounter_ % kSlots), anims.empty() ? -1 : animation_, t,
                           glm::value_ptr(v), glm::value_ptr(p));
    if (!r) throw ViewerError{"animated G-buffer: " + r.error().message};
    gb = *r;
  }

  ArOutputImage outs[2]{};
  const ChannelInfo& ch = kChannels[channel_];
  const int styleI = shownStyle(viewKey_.style, anim_ != nullptr);
  outs[0].output = channel_ == 0 ? ArOutput(styleI) : ch.output;
  // Both images go back to the state their next reader needs: the composite samples the
  // display image, the probe copies a texel of S.
  outs[0].image = hostOutput(display_, e, displayWritten_, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                             VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  outs[1].output = AR_OUTPUT_S;
  outs[1].image = hostOutput(sImage_, e, sWritten_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                             VK_ACCESS_2_TRANSFER_READ_BIT);
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  ri.frameIndex = viewFrame_;
  ri.gbuffer = anim_ ? &gb : nullptr;
  ri.outputs = outs;
  ri.outputCount = 2;
  checkAr(arRecordView(view_, cmd, &ri), ctx_, "arRecordView");
  slot.frameIndex = viewFrame_++;
  slot.recordedView = true;
  displayWritten_ = sWritten_ = true;

  // The S texel under the cursor, for the ARM panel's marker.
  const float scale = float(e.width) / std::max(ImGui::GetIO().DisplaySize.x, 1.0f);
  const int px = int(cursor_.x * scale), py = int(cursor_.y * scale);
  slot.probePending = px >= 0 && py >= 0 && px < int(e.width) && py < int(e.height);
  if (slot.probePending) {
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageOffset = {px, py, 0};
    copy.imageExtent = {1, 1, 1};
    vkCmdCopyImageToBuffer(cmd, sImage_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, slot.probe.buffer, 1, &copy);
    VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2, nullptr, VK_PIPELINE_STAGE_2_COPY_BIT,
                            VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &toHost;
    vkCmdPipelineBarrier2(cmd, &dep);
  }
  slot.cpuRecordMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// After the slot's fence: the probe texel and the module's pass timings of that recording.
void Viewer::readSlot(FrameSlot& slot) {
  if (!slot.submitted) return;
  if (slot.probePending) {
    const float* texel = static_cast<const float*>(slot.probe.mapped);
    probeS_ = glm::vec2(texel[0], texel[1]);
    probeValid_ = std::isfinite(texel[0]) && std::isfinite(texel[1]) && (texel[0] != 0.0f || texel[1] != 0.0f);
    slot.probePending = false;
  }
  if (slot.recordedView && view_) {
    uint32_t n = 0;
    if (arGetViewPassTimings(view_, slot.frameIndex, nullptr, &n) == AR_SUCCESS && n > 0) {
      timings_.resize(n);
      if (arGetViewPassTimings(view_, slot.frameIndex, timings_.data(), &n) == AR_SUCCESS) {
        timings_.resize(n);
        gpuTotalMs_ = 0.0;
        for (const auto& t : timings_) gpuTotalMs_ += t.milliseconds;
      } else {
        timings_.clear();
      }
    }
    slot.recordedView = false;
  }
}

void Viewer::writeScreenshot(const std::string& path, const HostBuffer& buf, VkExtent2D e) {
  ar::Image img = ar::Image::filled(e.width, e.height, 3);
  const auto* px = static_cast<const uint8_t*>(buf.mapped);
  const bool bgr = swap_->format.format == VK_FORMAT_B8G8R8A8_SRGB || swap_->format.format == VK_FORMAT_B8G8R8A8_UNORM;
  for (size_t i = 0; i < size_t(e.width) * e.height; ++i)
    for (int c = 0; c < 3; ++c) img.pixels[3 * i + size_t(c)] = float(px[4 * i + size_t(bgr ? 2 - c : c)]) / 255.0f;
  // The bytes are already display-encoded: store them as they are.
  if (auto r = ar::writePng8(path, img, false); !r) throw ViewerError{"screenshot " + path + ": " + r.error().message};
  std::printf("ar-view: wrote %s (%ux%u)\n", path.c_str(), e.width, e.height);
  std::fflush(stdout);
}

void Viewer::frame() {
  finishJob();
  applyEvents();
  int fbw = 0, fbh = 0;
  glfwGetFramebufferSize(window_, &fbw, &fbh);
  const bool minimised = iconified_ || zeroSize_ || fbw <= 0 || fbh <= 0;
  if (minimised) {
    swapchainValid_ = swapchainValid_ && !zeroSize_;
    if (scripted_) clock_ += 1.0 / opt_.scriptFps;  // the script goes on (it may restore the window)
    else glfwWaitEventsTimeout(0.1);
    return;
  }
  if (!swapchainValid_ || uint32_t(fbw) != swap_->extent.width || uint32_t(fbh) != swap_->extent.height) {
    recreateSwapchain();
    if (!swapchainValid_) return;
  }

  ImGuiIO& io = ImGui::GetIO();
  int ww = 0, wh = 0;
  glfwGetWindowSize(window_, &ww, &wh);
  io.DisplaySize = ImVec2(float(std::max(ww, 1)), float(std::max(wh, 1)));
  io.DisplayFramebufferScale = ImVec2(float(fbw) / io.DisplaySize.x, float(fbh) / io.DisplaySize.y);
  const auto now = Clock::now();
  const double realDt = std::chrono::duration<double>(now - lastFrame_).count();
  lastFrame_ = now;
  cpuFrameMs_ = 0.9 * cpuFrameMs_ + 0.1 * realDt * 1000.0;
  const double dt = scripted_ ? 1.0 / opt_.scriptFps : std::clamp(realDt, 1e-4, 0.25);
  io.DeltaTime = float(dt);
  if (anim_ && playing_) animTime_ += dt;
  ImGui_ImplVulkan_NewFrame();
  ImGui::NewFrame();
  buildUi();
  ImGui::Render();

  // A change that needs a new view starts one when no drag is in progress.
  if (view_ && !jobBusy_ && !(wantedKey() == viewKey_) && !buttons_[0]) startJob(std::nullopt);

  FrameSlot& slot = slots_[frameCounter_ % kSlots];
  if (slot.submitted) {
    ARV_CHECK(vkWaitForFences(host_->device, 1, &slot.fence, VK_TRUE, UINT64_MAX));
    readSlot(slot);
  }
  uint32_t imageIndex = 0;
  VkResult acq = vkAcquireNextImageKHR(host_->device, swap_->swapchain, UINT64_MAX, slot.acquired, VK_NULL_HANDLE,
                                       &imageIndex);
  if (acq == VK_ERROR_OUT_OF_DATE_KHR) {
    recreateSwapchain();
    return;
  }
  if (acq != VK_SUBOPTIMAL_KHR) ARV_CHECK(acq);

  ARV_CHECK(vkResetFences(host_->device, 1, &slot.fence));
  VkCommandBuffer cmd = slot.cmd;
  ARV_CHECK(vkResetCommandBuffer(cmd, 0));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  ARV_CHECK(vkBeginCommandBuffer(cmd, &begin));
  const bool ready = view_ && !jobBusy_;
  if (ready) recordModule(slot, cmd);

  VkClearValue clear{};
  clear.color = {{style_.background[0], style_.background[1], style_.background[2], 1.0f}};
  VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rp.renderPass = swap_->renderPass;
  rp.framebuffer = swap_->framebuffers[imageIndex];
  rp.renderArea = {{0, 0}, swap_->extent};
  rp.clearValueCount = 1;
  rp.pClearValues = &clear;
  vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
  if (displayWritten_) {
    CompositeParams cp;
    const ChannelInfo& ch = kChannels[viewKey_.channel];
    cp.mode = viewKey_.channel == 0 ? 0 : ch.mode;
    cp.channel = ch.component;
    cp.coverage = ch.coverage ? 1 : 0;
    cp.range = ch.output == AR_OUTPUT_CURVATURE ? channelRange_
               : ch.output == AR_OUTPUT_SIGMA  ? std::max(desc_.sigmaMax, desc_.sigma)
                                               : 1.0f;
    if (ch.output == AR_OUTPUT_LAMBDA) cp.range = channelRange_;
    std::copy(style_.background, style_.background + 3, cp.background);
    composite_->record(cmd, swap_->extent, cp);
  }
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
  vkCmdEndRenderPass(cmd);

  std::string shot;
  if (!screenshotQueue_.empty()) {
    shot = screenshotQueue_.front();
    screenshotQueue_.erase(screenshotQueue_.begin());
  } else if (!opt_.screenshot.empty() && opt_.frames > 0 && ready && readyFrames_ + 1 == opt_.frames) {
    shot = opt_.screenshot;
  }
  HostBuffer shotBuffer;
  if (!shot.empty()) {
    if (!swap_->canCopyFrom) throw ViewerError{"screenshot: the swapchain images cannot be copied from on this device"};
    shotBuffer.create(*host_, VkDeviceSize(swap_->extent.width) * swap_->extent.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    b.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    b.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    b.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = swap_->images[imageIndex];
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {swap_->extent.width, swap_->extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, b.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, shotBuffer.buffer, 1, &copy);
    b.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    b.srcAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
    b.dstStageMask = VK_PIPELINE_STAGE_2_NONE;
    b.dstAccessMask = VK_ACCESS_2_NONE;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2, nullptr, VK_PIPELINE_STAGE_2_COPY_BIT,
                            VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &toHost;
    vkCmdPipelineBarrier2(cmd, &dep);
  }
  ARV_CHECK(vkEndCommandBuffer(cmd));

  if (loseDevice_) {
    // Fault injection: this submit "fails" as a lost device would; nothing was submitted.
    throw ViewerError{"vkQueueSubmit failed: VkResult " + std::to_string(VK_ERROR_DEVICE_LOST) + " (injected)",
                      VK_ERROR_DEVICE_LOST};
  }
  const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &slot.acquired;
  si.pWaitDstStageMask = &waitStage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &swap_->renderDone[imageIndex];
  ARV_CHECK(vkQueueSubmit(host_->queue, 1, &si, slot.fence));
  slot.submitted = true;
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &swap_->renderDone[imageIndex];
  pi.swapchainCount = 1;
  pi.pSwapchains = &swap_->swapchain;
  pi.pImageIndices = &imageIndex;
  const VkResult pres = vkQueuePresentKHR(host_->queue, &pi);
  if (!shot.empty()) {
    ARV_CHECK(vkWaitForFences(host_->device, 1, &slot.fence, VK_TRUE, UINT64_MAX));
    writeScreenshot(shot, shotBuffer, swap_->extent);
  }
  ++frameCounter_;
  if (ready) {
    ++readyFrames_;
    if (scripted_) clock_ += 1.0 / opt_.scriptFps;
  }
  if (pres == VK_ERROR_OUT_OF_DATE_KHR || pres == VK_SUBOPTIMAL_KHR) recreateSwapchain();
  else ARV_CHECK(pres);
  if (opt_.frames > 0 && readyFrames_ >= opt_.frames) quit_ = true;
}

// ------------------------------------------------------------------------------ UI

void Viewer::armPanel() {
  const ImGuiIO& io = ImGui::GetIO();
  const float panelW = armSize_ + 20.0f;
  ImGui::SetNextWindowPos(ImVec2(8.0f, io.DisplaySize.y - 8.0f), ImGuiCond_Always, ImVec2(0.0f, 1.0f));
  ImGui::SetNextWindowSize(ImVec2(panelW, 0.0f), ImGuiCond_Always);
  ImGui::Begin("Apparent Relief Map", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings);
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  armMin_ = glm::vec2(p0.x, p0.y);
  ImGui::InvisibleButton("arm-canvas", ImVec2(armSize_, armSize_));
  const bool active = ImGui::IsItemActive();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  // The canvas at 64×64 cells: k1 right, k2 up; the upper-left triangle (k1 < k2) is never
  // sampled and is shown dimmed.
  constexpr int kCells = 64;
  const float cell = armSize_ / kCells;
  for (int j = 0; j < kCells; ++j)
    for (int i = 0; i < kCells; ++i) {
      const double u = (i + 0.5) / kCells, v = (j + 0.5) / kCells;
      float r = canvas_->relief(u, v);
      const bool live = u >= 1.0 - v;  // k1 = 2u − 1 ≥ k2 = 1 − 2v
      if (!live) r = 0.25f + 0.3f * r;
      const ImU32 c = ImGui::ColorConvertFloat4ToU32(ImVec4(r, r, r, 1.0f));
      dl->AddRectFilled(ImVec2(p0.x + i * cell, p0.y + j * cell), ImVec2(p0.x + (i + 1) * cell, p0.y + (j + 1) * cell), c);
    }
  dl->AddLine(ImVec2(p0.x, p0.y + armSize_), ImVec2(p0.x + armSize_, p0.y), IM_COL32(255, 180, 0, 160));
  // Where the pixel under the cursor lands in the ARM.
  if (probeValid_ && !io.WantCaptureMouse) {
    double u, v;
    ArmCanvas::descriptorToUv(probeS_.x, probeS_.y, u, v);
    const ImVec2 m(p0.x + float(u) * armSize_, p0.y + float(v) * armSize_);
    dl->AddCircle(m, 6.0f, IM_COL32(255, 40, 40, 255), 16, 2.0f);
    dl->AddLine(ImVec2(m.x - 9, m.y), ImVec2(m.x + 9, m.y), IM_COL32(255, 40, 40, 255));
    dl->AddLine(ImVec2(m.x, m.y - 9), ImVec2(m.x, m.y + 9), IM_COL32(255, 40, 40, 255));
  }
  if (ImGui::IsItemHovered() || active) {
    const ImVec2 m = io.MousePos;
    dl->AddCircle(m, brush_.radius * armSize_, IM_COL32(80, 200, 255, 200), 32, 1.5f);
  }
  if (active && io.MouseDown[0]) {
    const double u = std::clamp(double(io.MousePos.x - p0.x) / armSize_, 0.0, 1.0);
    const double v = std::clamp(double(io.MousePos.y - p0.y) / armSize_, 0.0, 1.0);
    if (!painting_) {
      canvas_->beginStroke();
      painting_ = true;
    }
    canvas_->strokeTo(u, v, brush_);
  } else if (painting_) {
    canvas_->endStroke();
    painting_ = false;
  }
  ImGui::SliderFloat("value", &brush_.value, 0.0f, 1.0f);
  ImGui::SliderFloat("radius", &brush_.radius, 0.005f, 0.5f, "%.3f", ImGuiSliderFlags_Logarithmic);
  ImGui::SliderFloat("hardness", &brush_.hardness, 0.0f, 1.0f);
  ImGui::BeginDisabled(!canvas_->canUndo());
  if (ImGui::Button("undo")) canvas_->undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!canvas_->canRedo());
  if (ImGui::Button("redo")) canvas_->redo();
  ImGui::EndDisabled();
  ImGui::InputText("file", armPath_, sizeof armPath_);
  if (ImGui::Button("save 16-bit PNG")) {
    auto r = canvas_->savePng16(armPath_);
    status_ = r ? std::string("saved ") + armPath_ : "save failed: " + r.error().message;
  }
  ImGui::SameLine();
  if (ImGui::Button("load")) {
    auto c = ArmCanvas::load(armPath_);
    if (c) {
      canvas_ = std::move(*c);
      uploadedArmRevision_ = ~0ull;
      status_ = std::string("loaded ") + armPath_;
    } else {
      status_ = "load failed: " + c.error().message;
    }
  }
  ImGui::End();
}

void Viewer::buildUi() {
  const ImGuiIO& io = ImGui::GetIO();
  if (!showUi_) return;
  const float panelW = 360.0f;
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - panelW, 0.0f), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(panelW, io.DisplaySize.y), ImGuiCond_Always);
  ImGui::Begin("ar-view", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  if (jobBusy_) {
    const double s = std::chrono::duration<double>(Clock::now() - jobStart_).count();
    ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.2f, 1.0f), "%s ... %.1f s %c", status_.c_str(), s, "|/-\\"[int(s * 8) % 4]);
  } else {
    ImGui::TextWrapped("%s", status_.c_str());
  }
  ImGui::Text("%s: %u vertices, %u triangles", meshPath_.empty() ? "default scene" : meshPath_.c_str(),
              meshInfo_.vertexCount, meshInfo_.triangleCount);
  ImGui::InputText("mesh", openPath_, sizeof openPath_);
  ImGui::SameLine();
  if (ImGui::Button("open") && !jobBusy_) startJob(std::string(openPath_));

  section("Style");
  ImGui::Combo("style", &style_i_, kStyleNames, kStyleCount);
  const char* channelNames[kChannelCount];
  for (int i = 0; i < kChannelCount; ++i) channelNames[i] = kChannels[i].name;
  ImGui::Combo("show", &channel_, channelNames, kChannelCount);
  if (channel_ > 0) ImGui::SliderFloat("range", &channelRange_, 1e-4f, 1e4f, "%.4g", ImGuiSliderFlags_Logarithmic);

  section("Descriptor");
  bool d = false;
  d |= ImGui::SliderFloat("sigma", &desc_.sigma, 0.5f, 64.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
  d |= ImGui::SliderFloat("alpha (0 auto)", &desc_.alpha, 0.0f, 1000.0f, "%.3f", ImGuiSliderFlags_Logarithmic);
  d |= ImGui::SliderInt("bits", &desc_.bits, 2, 24);
  d |= ImGui::SliderFloat("gamma", &desc_.gamma, 0.0f, 2.0f);
  d |= ImGui::SliderFloat("alphaL", &desc_.alphaL, 1e-4f, 1e6f, "%.4g", ImGuiSliderFlags_Logarithmic);
  d |= ImGui::SliderFloat("beta", &desc_.beta, -10.0f, 10.0f);
  d |= ImGui::SliderFloat("epsilon", &desc_.epsilon, 1e-3f, 1.0f, "%.3f", ImGuiSliderFlags_Logarithmic);
  int lod = desc_.lod == AR_LOD_DEPTH ? 1 : desc_.lod == AR_LOD_FOCUS ? 2 : 0;
  const char* lods[] = {"off", "depth", "focus"};
  if (ImGui::Combo("LOD", &lod, lods, 3)) desc_.lod = lod == 1 ? AR_LOD_DEPTH : lod == 2 ? AR_LOD_FOCUS : AR_LOD_OFF;
  if (desc_.lod != AR_LOD_OFF) {
    ImGui::SliderInt("scales", &desc_.scales, 2, 8);
    ImGui::SliderFloat("sigma min", &desc_.sigmaMin, 0.5f, 64.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("sigma max", &desc_.sigmaMax, 0.5f, 64.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
    if (desc_.sigmaMax < desc_.sigmaMin) desc_.sigmaMax = desc_.sigmaMin;
  }
  if (desc_.lod == AR_LOD_DEPTH) {
    d |= ImGui::SliderFloat("depth near", &desc_.depthNear, 1e-3f, 1e4f, "%.3g", ImGuiSliderFlags_Logarithmic);
    d |= ImGui::SliderFloat("depth far", &desc_.depthFar, 1e-3f, 1e4f, "%.3g", ImGuiSliderFlags_Logarithmic);
    d |= ImGui::SliderFloat("sigma near", &desc_.sigmaNear, 0.5f, 64.0f);
    d |= ImGui::SliderFloat("sigma far", &desc_.sigmaFar, 0.5f, 64.0f);
  }
  if (desc_.lod == AR_LOD_FOCUS) {
    d |= ImGui::SliderFloat("focus radius", &desc_.focusRadius, 1.0f, 4096.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
    ImGui::Checkbox("focus follows the cursor", &focusFollows_);
    ImGui::GetForegroundDrawList()->AddCircle(ImVec2(desc_.focusX / io.DisplayFramebufferScale.x,
                                                     desc_.focusY / io.DisplayFramebufferScale.y),
                                              desc_.focusRadius / io.DisplayFramebufferScale.x, IM_COL32(255, 200, 0, 90), 48);
  }
  if (d) paramsDirty_ = true;

  section("Shading");
  bool s = false;
  // The light: drag on the sphere (camera space, towards the light; x right, y up).
  {
    const float size = 110.0f;
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    ImGui::InvisibleButton("light", ImVec2(size, size));
    const ImVec2 c(p0.x + size / 2, p0.y + size / 2);
    const float r = size / 2 - 4.0f;
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddCircleFilled(c, r, IM_COL32(60, 60, 70, 255), 48);
    dl->AddCircle(c, r, IM_COL32(200, 200, 200, 255), 48);
    if (ImGui::IsItemActive()) {
      float x = (io.MousePos.x - c.x) / r, y = -(io.MousePos.y - c.y) / r;
      const float l2 = x * x + y * y;
      if (l2 > 1.0f) x /= std::sqrt(l2), y /= std::sqrt(l2);
      style_.light[0] = x;
      style_.light[1] = y;
      style_.light[2] = std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
      s = true;
    }
    const glm::vec3 l = glm::normalize(glm::make_vec3(style_.light) + glm::vec3(1e-12f));
    dl->AddCircleFilled(ImVec2(c.x + l.x * r, c.y - l.y * r), 5.0f,
                        l.z >= 0.0f ? IM_COL32(255, 230, 120, 255) : IM_COL32(120, 100, 60, 255));
    ImGui::SameLine();
    ImGui::Text("light\n%.2f %.2f %.2f", style_.light[0], style_.light[1], style_.light[2]);
  }
  s |= ImGui::ColorEdit3("background", style_.background);
  s |= ImGui::ColorEdit3("base colour", style_.baseColor);
  static const std::vector<std::string> xtoons = ar::builtinXToonNames();
  if (ImGui::BeginCombo("X-Toon", xtoonName_.c_str())) {
    for (const auto& n : xtoons)
      if (ImGui::Selectable(n.c_str(), n == xtoonName_)) xtoonName_ = n, s = true;
    ImGui::EndCombo();
  }
  ImGui::InputText("X-Toon file", xtoonPath_, sizeof xtoonPath_);
  ImGui::SameLine();
  if (ImGui::Button("use")) xtoonName_ = xtoonPath_, s = true;
  static const std::vector<std::string> arms = ar::builtinArmNames();
  if (ImGui::BeginCombo("ARM preset", armName_.c_str())) {
    for (const auto& n : arms)
      if (ImGui::Selectable(n.c_str(), n == armName_)) {
        auto c = ArmCanvas::load(n);
        if (c) {
          armName_ = n;
          canvas_ = std::move(*c);
          uploadedArmRevision_ = ~0ull;
        }
      }
    ImGui::EndCombo();
  }
  s |= ImGui::SliderFloat("minimal band", &style_.minimalBand, 0.0f, 1.0f);
  s |= ImGui::SliderFloat("exaggeration a", &style_.exaggerationA, 0.01f, 1000.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
  s |= ImGui::SliderFloat("ambient", &style_.ambient, 0.0f, 1.0f);
  s |= ImGui::SliderFloat("beta max", &style_.betaMax, 0.0f, 30.0f);
  int levels = int(style_.levels);
  if (ImGui::SliderInt("levels", &levels, 1, int(kMeshLevels))) style_.levels = uint32_t(levels);
  if (s) styleDirty_ = true;

  if (anim_ && !anim_->animations().empty()) {
    section("Animation");
    const auto& anims = anim_->animations();
    if (ImGui::BeginCombo("animation", anims[size_t(animation_)].name.c_str())) {
      for (size_t i = 0; i < anims.size(); ++i)
        if (ImGui::Selectable((anims[i].name.empty() ? "#" + std::to_string(i) : anims[i].name).c_str(),
                              int(i) == animation_))
          animation_ = int(i), animTime_ = 0.0;
      ImGui::EndCombo();
    }
    ImGui::Checkbox("play", &playing_);
    float t = float(animTime_);
    const auto& a = anims[size_t(animation_)];
    if (ImGui::SliderFloat("time", &t, 0.0f, float(std::max(a.end - a.start, 1e-3)), "%.2f s")) {
      animTime_ = t;
      playing_ = false;
    }
  }

  section("Frame time");
  ImGui::Text("CPU frame %.1f ms, module record %.2f ms", cpuFrameMs_, slots_[0].cpuRecordMs);
  if (!timings_.empty()) {
    ImGui::Text("GPU passes %.2f ms (%zu passes)", gpuTotalMs_, timings_.size());
    if (ImGui::TreeNode("passes")) {
      for (const auto& t : timings_) ImGui::Text("%7.3f ms  %s", t.milliseconds, t.name);
      ImGui::TreePop();
    }
  } else {
    ImGui::TextDisabled("GPU passes: no timestamps yet");
  }
  ImGui::TextDisabled("keys: 1-5 style, c channel, f focus LOD, tab UI,\nctrl+z/y undo/redo, r reframe, space play");
  ImGui::End();
  armPanel();
}

// ------------------------------------------------------------------------------ run

int Viewer::run() {
  scripted_ = !opt_.script.empty();
  if (scripted_) {
    std::vector<InputEvent> ev;
    std::string err;
    if (!parseScript(opt_.script, ev, err)) {
      std::fprintf(stderr, "ar-view: %s\n", err.c_str());
      return 2;
    }
    script_.assign(ev.begin(), ev.end());
  }
  style_i_ = styleIndex(opt_.style);
  if (style_i_ < 0) {
    std::fprintf(stderr, "ar-view: unknown style '%s' (cel, cartoon, minimal, exaggerated, descriptor)\n", opt_.style.c_str());
    return 2;
  }
  if (!opt_.mesh.empty() && !std::filesystem::exists(opt_.mesh)) {
    std::fprintf(stderr, "ar-view: mesh file '%s' does not exist\n", opt_.mesh.c_str());
    return 1;
  }
  showUi_ = !opt_.hideUi;
  try {
    createWindow();
    host_ = std::make_unique<VulkanHost>(window_, HostOptions{opt_.validate, opt_.deviceName});
    std::printf("ar-view: device %s\n", host_->properties.deviceName);
    VkCommandPoolCreateInfo cpci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    cpci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    cpci.queueFamilyIndex = host_->family;
    ARV_CHECK(vkCreateCommandPool(host_->device, &cpci, nullptr, &pool_));
    VkCommandBuffer cmds[kSlots];
    VkCommandBufferAllocateInfo cbai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, nullptr, pool_,
                                     VK_COMMAND_BUFFER_LEVEL_PRIMARY, kSlots};
    ARV_CHECK(vkAllocateCommandBuffers(host_->device, &cbai, cmds));
    for (uint32_t i = 0; i < kSlots; ++i) {
      slots_[i].cmd = cmds[i];
      VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
      ARV_CHECK(vkCreateFence(host_->device, &fci, nullptr, &slots_[i].fence));
      VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
      ARV_CHECK(vkCreateSemaphore(host_->device, &sci, nullptr, &slots_[i].acquired));
      slots_[i].probe.create(*host_, 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    }
    swap_ = std::make_unique<Swapchain>(*host_);
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    swapchainValid_ = swap_->recreate(uint32_t(std::max(w, 1)), uint32_t(std::max(h, 1)));
    if (!swapchainValid_) throw ViewerError{"the window has no size"};
    composite_ = std::make_unique<Composite>(*host_, swap_->renderPass);
    resizeTargets();
    initImGui();
    createModule();
    std::snprintf(openPath_, sizeof openPath_, "%s", opt_.mesh.c_str());
    startJob(opt_.mesh);
    while (!quit_ && !glfwWindowShouldClose(window_)) {
      glfwPollEvents();
      frame();
    }
    if (host_) ARV_CHECK(vkDeviceWaitIdle(host_->device));
  } catch (const ViewerError& e) {
    std::fprintf(stderr, "ar-view: %s\n", e.message.c_str());
    if (e.result == VK_ERROR_DEVICE_LOST) {
      std::fprintf(stderr, "ar-view: the Vulkan device was lost; closing (nothing was written)\n");
      exitCode_ = 3;
    } else {
      exitCode_ = 1;
    }
  }
  shutdown();
  if (opt_.validate && VulkanHost::validationMessages() > 0 && exitCode_ == 0) {
    std::fprintf(stderr, "ar-view: %u validation message(s)\n", VulkanHost::validationMessages());
    return 4;
  }
  return exitCode_;
}

}  // namespace

int runViewer(const ViewerOptions& options) {
  Viewer v(options);
  return v.run();
}

}  // namespace arview
