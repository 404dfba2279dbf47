// A test double of OpenHaptics' HD library (built as libHD.so in the build tree): the C functions
// of HD/hd.h that TouchDevice resolves, with a real scheduler thread running the scheduled
// callbacks at 1 kHz, over a simulated Touch in the HD frame (millimetres, x right, y up, z toward
// the operator), plus fakeHd* functions the tests resolve with dlsym.
//
// The mechanism is a Touch's: usable workspace x -80..80, y -50..90, z -40..60 mm (its centre at
// (0, 20, 10) mm, so a backend that forgets it is off by 20 mm), continuous force 0.88 N, peak
// force 3.3 N (forces are clamped there, as HD_MAX_FORCE_CLAMPING does), the handle stays inside
// the usable workspace, two stylus buttons, force reaches the handle at hdEndFrame only while
// HD_FORCE_OUTPUT is enabled. With six output degrees of freedom (fakeHdSetOutputDof) it is a
// Phantom Premium 6-DOF whose gimbal renders HD_CURRENT_TORQUE (mN m). A triggered fault pushes
// HD_DEVICE_FAULT at the next hdEndFrame and drops the force output, as the driver does when the
// device is lost.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

namespace {

using HHD = unsigned int;
using HDCallbackCode = unsigned int;
using HDSchedulerHandle = unsigned long;
using HDSchedulerCallback = HDCallbackCode (*)(void*);
struct HDErrorInfo {
  unsigned int errorCode;
  int internalErrorCode;
  HHD hHD;
};

constexpr unsigned int kSuccess = 0x0000, kInvalidEnum = 0x0100, kDeviceFault = 0x0300,
                       kCommConfigError = 0x0303, kIllegalBegin = 0x0400;
constexpr HHD kInvalidHandle = 0xFFFFFFFFu;
constexpr double kMin[3] = {-80, -50, -40}, kMax[3] = {80, 90, 60};

struct Callback {
  HDSchedulerHandle handle;
  HDSchedulerCallback fn;
  void* data;
};

struct Device {
  std::recursive_mutex mutex;  // the scheduler thread and the caller both touch the state
  int device_count = 1;
  bool initialized = false;
  bool force_output = true;  // the driver's default after hdInitDevice
  bool in_frame = false;
  bool fault_pending = false;
  std::vector<unsigned int> errors;
  double position[3] = {0, 20, 10};
  double velocity[3] = {0, 0, 0};
  double transform[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 20, 10, 1};
  double angular_velocity[3] = {0, 0, 0};
  bool angular_velocity_supported = true;
  int buttons = 0;
  double pending_force[3] = {0, 0, 0};
  double rendered_force[3] = {0, 0, 0};
  int output_dof = 3;  // 6: a Phantom Premium 6-DOF, whose gimbal renders HD_CURRENT_TORQUE
  double pending_torque[3] = {0, 0, 0};   // mN m, HD frame
  double rendered_torque[3] = {0, 0, 0};  // mN m, HD frame
  long frames = 0;
  std::vector<Callback> callbacks;
  HDSchedulerHandle next_handle = 1;
};

Device g;
std::thread g_scheduler;
std::atomic<bool> g_running{false};

void pushError(unsigned int code) {
  g.errors.push_back(code);
}

void tick() {
  std::vector<Callback> callbacks;
  {
    std::lock_guard<std::recursive_mutex> lock(g.mutex);
    callbacks = g.callbacks;
  }
  for (const Callback& c : callbacks) {
    if (c.fn(c.data) == 0) {  // HD_CALLBACK_DONE
      std::lock_guard<std::recursive_mutex> lock(g.mutex);
      std::erase_if(g.callbacks, [&](const Callback& x) { return x.handle == c.handle; });
    }
  }
}

void schedulerLoop() {
  auto next = std::chrono::steady_clock::now();
  while (g_running.load()) {
    tick();
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
}

}  // namespace

extern "C" {

// --- The HD API (HD/hdDevice.h, HD/hdScheduler.h) ---------------------------------------------

HHD hdInitDevice(const char* config_name) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  const bool known = config_name == nullptr || std::strcmp(config_name, "Default Device") == 0;
  if (g.device_count == 0 || !known) {
    pushError(kCommConfigError);
    return kInvalidHandle;
  }
  g.initialized = true;
  g.force_output = true;
  return 1;
}

void hdDisableDevice(HHD) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.initialized = false;
  g.force_output = false;
  std::memset(g.rendered_force, 0, sizeof g.rendered_force);
  std::memset(g.rendered_torque, 0, sizeof g.rendered_torque);
}

void hdMakeCurrentDevice(HHD) {}

HDErrorInfo hdGetError() {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  if (g.errors.empty()) return {kSuccess, 0, 1};
  const unsigned int code = g.errors.back();  // most recent first
  g.errors.pop_back();
  return {code, 0, 1};
}

const char* hdGetErrorString(unsigned int code) {
  switch (code) {
    case kSuccess:
      return "No error";
    case kDeviceFault:
      return "Device fault";
    case kCommConfigError:
      return "Communication configuration error";
    case kIllegalBegin:
      return "Illegal begin frame";
    default:
      return "Invalid enum";
  }
}

void hdEnable(unsigned int cap) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  if (cap == 0x4000) g.force_output = true;  // HD_FORCE_OUTPUT
}

void hdDisable(unsigned int cap) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  if (cap == 0x4000) {
    g.force_output = false;
    std::memset(g.rendered_force, 0, sizeof g.rendered_force);
    std::memset(g.rendered_torque, 0, sizeof g.rendered_torque);
  }
}

void hdBeginFrame(HHD) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  if (g.in_frame) pushError(kIllegalBegin);
  g.in_frame = true;
  std::memset(g.pending_force, 0, sizeof g.pending_force);
  std::memset(g.pending_torque, 0, sizeof g.pending_torque);
}

void hdEndFrame(HHD) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.in_frame = false;
  ++g.frames;
  if (g.fault_pending) {
    g.fault_pending = false;
    g.force_output = false;
    pushError(kDeviceFault);
  }
  if (!g.force_output) {
    std::memset(g.rendered_force, 0, sizeof g.rendered_force);
    std::memset(g.rendered_torque, 0, sizeof g.rendered_torque);
    return;
  }
  const double* f = g.pending_force;
  const double n = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  const double s = n > 3.3 ? 3.3 / n : 1.0;  // HD_NOMINAL_MAX_FORCE, clamped
  for (int i = 0; i < 3; ++i) g.rendered_force[i] = f[i] * s;
  std::memcpy(g.rendered_torque, g.pending_torque, sizeof g.pending_torque);
}

void hdGetDoublev(unsigned int name, double* out) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  switch (name) {
    case 0x2050:  // HD_CURRENT_POSITION
      std::memcpy(out, g.position, sizeof g.position);
      return;
    case 0x2051:  // HD_CURRENT_VELOCITY
      std::memcpy(out, g.velocity, sizeof g.velocity);
      return;
    case 0x2052:  // HD_CURRENT_TRANSFORM
      std::memcpy(out, g.transform, sizeof g.transform);
      return;
    case 0x2053:  // HD_CURRENT_ANGULAR_VELOCITY
      if (!g.angular_velocity_supported) break;
      std::memcpy(out, g.angular_velocity, sizeof g.angular_velocity);
      return;
    case 0x2551:  // HD_USABLE_WORKSPACE_DIMENSIONS
      for (int i = 0; i < 3; ++i) {
        out[i] = kMin[i];
        out[i + 3] = kMax[i];
      }
      return;
    case 0x2602:  // HD_NOMINAL_MAX_STIFFNESS (N/mm)
      out[0] = 1.26;
      return;
    case 0x2603:  // HD_NOMINAL_MAX_FORCE
      out[0] = 3.3;
      return;
    case 0x2604:  // HD_NOMINAL_MAX_CONTINUOUS_FORCE
      out[0] = 0.88;
      return;
    case 0x2609:  // HD_NOMINAL_MAX_DAMPING (N s/mm)
      out[0] = 0.003;
      return;
    case 0x2623:  // HD_NOMINAL_MAX_TORQUE_CONTINUOUS_FORCE (mN m per gimbal axis)
      if (g.output_dof < 6) break;
      out[0] = 188.0;
      out[1] = 188.0;
      out[2] = 48.0;
      return;
    default:
      break;
  }
  pushError(kInvalidEnum);
}

void hdGetIntegerv(unsigned int name, int* out) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  switch (name) {
    case 0x2000:  // HD_CURRENT_BUTTONS
      out[0] = g.buttons;
      return;
    case 0x2553:  // HD_INPUT_DOF
      out[0] = 6;
      return;
    case 0x2554:  // HD_OUTPUT_DOF
      out[0] = g.output_dof;
      return;
    case 0x2600:  // HD_UPDATE_RATE
      out[0] = 1000;
      return;
    default:
      pushError(kInvalidEnum);
  }
}

void hdSetDoublev(unsigned int name, const double* in) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  if (name == 0x2700) {  // HD_CURRENT_FORCE
    std::memcpy(g.pending_force, in, sizeof g.pending_force);
    return;
  }
  if (name == 0x2701 && g.output_dof >= 6) {  // HD_CURRENT_TORQUE (mN m), a driven gimbal only
    std::memcpy(g.pending_torque, in, sizeof g.pending_torque);
    return;
  }
  pushError(kInvalidEnum);
}

void hdStartScheduler() {
  if (g_running.exchange(true)) return;
  g_scheduler = std::thread(schedulerLoop);
}

void hdStopScheduler() {
  if (!g_running.exchange(false)) return;
  g_scheduler.join();
}

HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback fn, void* data, unsigned short) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  const HDSchedulerHandle handle = g.next_handle++;
  g.callbacks.push_back({handle, fn, data});
  return handle;
}

void hdUnschedule(HDSchedulerHandle handle) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  std::erase_if(g.callbacks, [&](const Callback& c) { return c.handle == handle; });
}

void hdScheduleSynchronous(HDSchedulerCallback fn, void* data, unsigned short) {
  if (!g_running.load()) {
    while (fn(data) != 0) {
    }
    return;
  }
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  struct Sync {
    HDSchedulerCallback fn;
    void* data;
    std::mutex* m;
    std::condition_variable* cv;
    bool* done;
  } sync{fn, data, &m, &cv, &done};
  const auto wrapper = [](void* p) -> HDCallbackCode {
    auto* s = static_cast<Sync*>(p);
    if (s->fn(s->data) != 0) return 1;
    std::lock_guard<std::mutex> lock(*s->m);
    *s->done = true;
    s->cv->notify_all();
    return 0;
  };
  hdScheduleAsynchronous(wrapper, &sync, 0);
  std::unique_lock<std::mutex> lock(m);
  cv.wait(lock, [&] { return done; });
}

// --- Test-only controls -----------------------------------------------------------------------

void fakeHdReset() {
  hdStopScheduler();
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.device_count = 1;
  g.initialized = false;
  g.force_output = true;
  g.in_frame = false;
  g.fault_pending = false;
  g.errors.clear();
  const double p[3] = {0, 20, 10};
  std::memcpy(g.position, p, sizeof p);
  std::memset(g.velocity, 0, sizeof g.velocity);
  std::memset(g.angular_velocity, 0, sizeof g.angular_velocity);
  g.angular_velocity_supported = true;
  const double t[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 20, 10, 1};
  std::memcpy(g.transform, t, sizeof t);
  g.buttons = 0;
  std::memset(g.pending_force, 0, sizeof g.pending_force);
  std::memset(g.rendered_force, 0, sizeof g.rendered_force);
  g.output_dof = 3;
  std::memset(g.pending_torque, 0, sizeof g.pending_torque);
  std::memset(g.rendered_torque, 0, sizeof g.rendered_torque);
  g.frames = 0;
  g.callbacks.clear();
}
void fakeHdSetDeviceCount(int count) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.device_count = count;
}
/// Moves the stylus tip (HD frame, mm); it stops at the usable workspace's boundary.
void fakeHdSetPosition(double x, double y, double z) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  const double p[3] = {x, y, z};
  for (int i = 0; i < 3; ++i) {
    g.position[i] = std::clamp(p[i], kMin[i], kMax[i]);
    g.transform[12 + i] = g.position[i];
  }
}
void fakeHdSetVelocity(double vx, double vy, double vz) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.velocity[0] = vx;
  g.velocity[1] = vy;
  g.velocity[2] = vz;
}
/// The stylus's rotation (HD frame), column-major 3x3 as in HD_CURRENT_TRANSFORM.
void fakeHdSetRotation(const double column_major[9]) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) g.transform[c * 4 + r] = column_major[c * 3 + r];
}
void fakeHdSetAngularVelocity(double wx, double wy, double wz, int supported) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.angular_velocity[0] = wx;
  g.angular_velocity[1] = wy;
  g.angular_velocity[2] = wz;
  g.angular_velocity_supported = supported != 0;
}
void fakeHdSetButtons(int mask) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.buttons = mask;
}
void fakeHdTriggerFault() {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.fault_pending = true;
}
void fakeHdRenderedForce(double out[3]) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  std::memcpy(out, g.rendered_force, sizeof g.rendered_force);
}
/// 6: a 6-DOF Phantom whose gimbal is driven (HD_CURRENT_TORQUE); 3: a Touch (the default).
void fakeHdSetOutputDof(int dof) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  g.output_dof = dof;
}
/// The torque the last frame rendered (mN m, HD frame).
void fakeHdRenderedTorque(double out[3]) {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  std::memcpy(out, g.rendered_torque, sizeof g.rendered_torque);
}
int fakeHdForceOutputEnabled() {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  return g.force_output ? 1 : 0;
}
int fakeHdInitialized() {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  return g.initialized ? 1 : 0;
}
long fakeHdFrames() {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  return g.frames;
}
int fakeHdSchedulerRunning() {
  return g_running.load() ? 1 : 0;
}
int fakeHdCallbackCount() {
  std::lock_guard<std::recursive_mutex> lock(g.mutex);
  return static_cast<int>(g.callbacks.size());
}

}  // extern "C"
