#include "operator_station/device/touch_device.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "common/log.hpp"

namespace tether {

namespace {

// From OpenHaptics' HD/hdDefines.h, HD/hdDevice.h and HD/hdScheduler.h (HD API 3.x).
using HHD = unsigned int;
using HDenum = unsigned int;
using HDerror = unsigned int;
using HDCallbackCode = unsigned int;
using HDSchedulerHandle = unsigned long;
using HDSchedulerCallback = HDCallbackCode (*)(void* user_data);  // HDCALLBACK: default on Linux
struct HDErrorInfo {
  HDerror errorCode;
  int internalErrorCode;
  HHD hHD;
};
constexpr HHD kHdInvalidHandle = 0xFFFFFFFFu;    // HD_INVALID_HANDLE
constexpr HDerror kHdSuccess = 0x0000;           // HD_SUCCESS
constexpr HDenum kCurrentButtons = 0x2000;       // HD_CURRENT_BUTTONS (int bit mask)
constexpr HDenum kCurrentPosition = 0x2050;      // HD_CURRENT_POSITION (3 doubles, mm)
constexpr HDenum kCurrentVelocity = 0x2051;      // HD_CURRENT_VELOCITY (3 doubles, mm/s)
constexpr HDenum kCurrentTransform = 0x2052;     // HD_CURRENT_TRANSFORM (16, column-major, mm)
constexpr HDenum kCurrentAngularVel = 0x2053;    // HD_CURRENT_ANGULAR_VELOCITY (3, rad/s)
constexpr HDenum kUsableWorkspace = 0x2551;      // HD_USABLE_WORKSPACE_DIMENSIONS (6, mm)
constexpr HDenum kInputDof = 0x2553;             // HD_INPUT_DOF (int)
constexpr HDenum kOutputDof = 0x2554;            // HD_OUTPUT_DOF (int)
constexpr HDenum kUpdateRate = 0x2600;           // HD_UPDATE_RATE (int, Hz)
constexpr HDenum kNominalMaxStiffness = 0x2602;  // HD_NOMINAL_MAX_STIFFNESS (N/mm)
constexpr HDenum kNominalMaxContinuousForce = 0x2604;  // HD_NOMINAL_MAX_CONTINUOUS_FORCE (N)
constexpr HDenum kNominalMaxDamping = 0x2609;          // HD_NOMINAL_MAX_DAMPING (N s/mm)
constexpr HDenum kNominalMaxTorque = 0x2623;     // HD_NOMINAL_MAX_TORQUE_CONTINUOUS_FORCE (3, mN m)
constexpr HDenum kCurrentForce = 0x2700;         // HD_CURRENT_FORCE (3 doubles, N)
constexpr HDenum kCurrentTorque = 0x2701;        // HD_CURRENT_TORQUE (3 doubles, mN m, Cartesian)
constexpr HDenum kForceOutput = 0x4000;          // HD_FORCE_OUTPUT
constexpr HDCallbackCode kCallbackDone = 0;      // HD_CALLBACK_DONE
constexpr HDCallbackCode kCallbackContinue = 1;  // HD_CALLBACK_CONTINUE
constexpr unsigned short kMaxPriority = 0xFFFF;  // HD_MAX_SCHEDULER_PRIORITY (USHRT_MAX)

// HD frame (x right, y up, z toward the operator) -> F_h (x forward, y left, z up).
const Eigen::Matrix3d& hdToFh() {
  static const Eigen::Matrix3d m = (Eigen::Matrix3d() << 0, 0, -1, -1, 0, 0, 0, 1, 0).finished();
  return m;
}

/// HD function errors (HD_INVALID_ENUM .. HD_BAD_HANDLE): a query this device does not answer.
bool isFunctionError(HDerror code) {
  return code >= 0x0100 && code < 0x0200;
}

}  // namespace

struct TouchDevice::Api {
  HHD (*hdInitDevice)(const char* config_name);
  void (*hdDisableDevice)(HHD);
  void (*hdBeginFrame)(HHD);
  void (*hdEndFrame)(HHD);
  HDErrorInfo (*hdGetError)();
  const char* (*hdGetErrorString)(HDerror);
  void (*hdEnable)(HDenum);
  void (*hdDisable)(HDenum);
  void (*hdGetDoublev)(HDenum, double*);
  void (*hdGetIntegerv)(HDenum, int*);
  void (*hdSetDoublev)(HDenum, const double*);
  void (*hdStartScheduler)();
  void (*hdStopScheduler)();
  HDSchedulerHandle (*hdScheduleAsynchronous)(HDSchedulerCallback, void*, unsigned short);
  void (*hdScheduleSynchronous)(HDSchedulerCallback, void*, unsigned short);
  void (*hdUnschedule)(HDSchedulerHandle);
};

namespace {

template <typename Fn>
void resolve(void* library, const std::string& path, const char* symbol, Fn& fn) {
  fn = reinterpret_cast<Fn>(dlsym(library, symbol));
  if (fn == nullptr) {
    throw std::runtime_error("OpenHaptics library " + path + ": no symbol " + symbol +
                             " (is it the HD library of OpenHaptics?)");
  }
}

}  // namespace

TouchDevice::TouchDevice(TouchOptions options) : options_(std::move(options)) {
  if (!(options_.watchdog_s > 0)) throw std::invalid_argument("touch: watchdog must be > 0 s");
  library_ = dlopen(options_.library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library_ == nullptr) {
    const char* why = dlerror();
    throw std::runtime_error("OpenHaptics library " + options_.library +
                             ": cannot load: " + (why ? why : "?") +
                             " (install OpenHaptics and the Touch device driver, or point "
                             "TETHER_HD_LIBRARY at its libHD.so)");
  }
  api_ = new Api{};
  try {
    const std::string& p = options_.library;
    resolve(library_, p, "hdInitDevice", api_->hdInitDevice);
    resolve(library_, p, "hdDisableDevice", api_->hdDisableDevice);
    resolve(library_, p, "hdBeginFrame", api_->hdBeginFrame);
    resolve(library_, p, "hdEndFrame", api_->hdEndFrame);
    resolve(library_, p, "hdGetError", api_->hdGetError);
    resolve(library_, p, "hdGetErrorString", api_->hdGetErrorString);
    resolve(library_, p, "hdEnable", api_->hdEnable);
    resolve(library_, p, "hdDisable", api_->hdDisable);
    resolve(library_, p, "hdGetDoublev", api_->hdGetDoublev);
    resolve(library_, p, "hdGetIntegerv", api_->hdGetIntegerv);
    resolve(library_, p, "hdSetDoublev", api_->hdSetDoublev);
    resolve(library_, p, "hdStartScheduler", api_->hdStartScheduler);
    resolve(library_, p, "hdStopScheduler", api_->hdStopScheduler);
    resolve(library_, p, "hdScheduleAsynchronous", api_->hdScheduleAsynchronous);
    resolve(library_, p, "hdScheduleSynchronous", api_->hdScheduleSynchronous);
    resolve(library_, p, "hdUnschedule", api_->hdUnschedule);
  } catch (...) {
    delete api_;
    dlclose(library_);
    throw;
  }
}

TouchDevice::~TouchDevice() {
  close();
  delete api_;
  dlclose(library_);
}

std::string TouchDevice::who() const {
  return "Touch device '" +
         (options_.device_name.empty() ? std::string("default") : options_.device_name) + "' (" +
         options_.library + ")";
}

void TouchDevice::drainErrors() {
  for (int i = 0; i < 64 && api_->hdGetError().errorCode != kHdSuccess; ++i) {
  }
}

std::string TouchDevice::errorText(unsigned int code) const {
  const char* s = api_->hdGetErrorString(code);
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%04x", code);
  return std::string(s ? s : "HD error") + " (HD error " + hex + ")";
}

void TouchDevice::open() {
  if (open_) return;
  drainErrors();  // the error stack from an earlier session
  const char* config = options_.device_name.empty() ? nullptr : options_.device_name.c_str();
  const HHD handle = api_->hdInitDevice(config);  // nullptr: HD_DEFAULT_DEVICE
  const HDErrorInfo init_error = api_->hdGetError();
  if (handle == kHdInvalidHandle || init_error.errorCode != kHdSuccess) {
    throw std::runtime_error(who() + ": hdInitDevice failed: " + errorText(init_error.errorCode) +
                             " (is the device plugged in and configured in Touch Setup?)");
  }
  handle_ = handle;
  // Forces off before the servo loop runs.
  api_->hdDisable(kForceOutput);

  double force = 0.0, stiffness = 0.0, damping = 0.0, ws[6] = {}, torque_mnm[3] = {};
  int input_dof = 3, output_dof = 3, rate = 1000;
  api_->hdGetDoublev(kNominalMaxContinuousForce, &force);
  api_->hdGetDoublev(kUsableWorkspace, ws);  // min x, y, z, max x, y, z (mm)
  api_->hdGetDoublev(kNominalMaxStiffness, &stiffness);
  api_->hdGetDoublev(kNominalMaxDamping, &damping);
  api_->hdGetIntegerv(kInputDof, &input_dof);
  api_->hdGetIntegerv(kUpdateRate, &rate);
  api_->hdGetIntegerv(kOutputDof, &output_dof);
  if (output_dof >= 6) api_->hdGetDoublev(kNominalMaxTorque, torque_mnm);
  const HDErrorInfo query_error = api_->hdGetError();
  const Eigen::Vector3d lo(ws[0], ws[1], ws[2]), hi(ws[3], ws[4], ws[5]);
  if (query_error.errorCode != kHdSuccess || !(force > 0) || !((hi - lo).minCoeff() > 0)) {
    const std::string why = query_error.errorCode != kHdSuccess
                                ? errorText(query_error.errorCode)
                                : "no continuous force or usable workspace";
    api_->hdDisableDevice(handle_);
    handle_ = kHdInvalidHandle;
    throw std::runtime_error(who() + ": cannot read the device's properties: " + why);
  }
  centre_mm_ = 0.5 * (lo + hi);
  has_orientation_ = input_dof >= 6;  // a gimbal with encoders
  // A driven gimbal: its weakest axis bounds the Cartesian torque.
  const double max_torque_nm =
      output_dof >= 6 ? std::min({torque_mnm[0], torque_mnm[1], torque_mnm[2]}) / 1000.0 : 0.0;
  const bool torque = max_torque_nm > 0;
  specs_ = DeviceSpecs{.max_force_n = force,
                       .workspace_radius_m = 0.5 * (hi - lo).minCoeff() / 1000.0,
                       .max_stiffness_n_per_m = stiffness * 1000.0,
                       .max_damping_ns_per_m = damping * 1000.0,
                       .button_count = 2,
                       .renders_force = true,
                       .renders_torque = torque,
                       .max_torque_nm = torque ? max_torque_nm : 0.0};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = DeviceReading{};
    have_reading_ = false;
    command_hd_.setZero();
    torque_hd_.setZero();
    commanded_ = false;
    ticks_since_command_ = 0;
    forces_on_ = false;
    faulted_ = false;
    fault_.clear();
  }
  fault_logged_ = false;
  read_angular_velocity_ = has_orientation_;
  watchdog_ticks_ =
      std::max<long>(1, static_cast<long>(options_.watchdog_s * (rate > 0 ? rate : 1000)));
  servo_handle_ = api_->hdScheduleAsynchronous(&TouchDevice::servoCallback, this, kMaxPriority);
  api_->hdStartScheduler();
  const HDErrorInfo start_error = api_->hdGetError();
  if (start_error.errorCode != kHdSuccess) {
    api_->hdStopScheduler();
    api_->hdUnschedule(servo_handle_);
    api_->hdDisableDevice(handle_);
    handle_ = kHdInvalidHandle;
    throw std::runtime_error(who() +
                             ": cannot start the scheduler: " + errorText(start_error.errorCode));
  }
  open_ = true;
  // The first servo tick gives the first reading (it comes within a millisecond or two).
  for (int i = 0; i < 1000; ++i) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (have_reading_ || faulted_) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

unsigned int TouchDevice::servoCallback(void* self) {
  return static_cast<TouchDevice*>(self)->servo();
}

unsigned int TouchDevice::servo() {
  api_->hdBeginFrame(handle_);
  double p[3] = {}, v[3] = {}, t[16] = {}, w[3] = {};
  int buttons = 0;
  api_->hdGetDoublev(kCurrentPosition, p);
  api_->hdGetDoublev(kCurrentVelocity, v);
  if (has_orientation_) {
    api_->hdGetDoublev(kCurrentTransform, t);
    if (read_angular_velocity_) api_->hdGetDoublev(kCurrentAngularVel, w);
  }
  api_->hdGetIntegerv(kCurrentButtons, &buttons);

  std::unique_lock<std::mutex> lock(mutex_);
  const bool want_on =
      software_enabled_ && commanded_ && !faulted_ && ticks_since_command_ < watchdog_ticks_;
  ++ticks_since_command_;
  if (want_on && !forces_on_) api_->hdEnable(kForceOutput);
  if (!want_on && forces_on_) api_->hdDisable(kForceOutput);
  forces_on_ = want_on;
  const Eigen::Vector3d f = want_on ? command_hd_ : Eigen::Vector3d::Zero();
  const Eigen::Vector3d tau = want_on ? torque_hd_ : Eigen::Vector3d::Zero();
  lock.unlock();
  api_->hdSetDoublev(kCurrentForce, f.data());
  if (specs_.renders_torque) api_->hdSetDoublev(kCurrentTorque, tau.data());
  api_->hdEndFrame(handle_);
  // Every error of this frame (most recent first). A function error can only be the optional
  // angular velocity, which this device then does not give: it is not read again. Any other
  // error is a fault.
  HDerror fault_code = kHdSuccess;
  for (int i = 0; i < 16; ++i) {
    const HDerror code = api_->hdGetError().errorCode;
    if (code == kHdSuccess) break;
    if (isFunctionError(code) && read_angular_velocity_) {
      read_angular_velocity_ = false;
      w[0] = w[1] = w[2] = 0.0;
    } else if (fault_code == kHdSuccess) {
      fault_code = code;
    }
  }

  const Eigen::Matrix3d& m = hdToFh();
  DeviceReading reading;
  reading.position_m = m * (Eigen::Vector3d(p[0], p[1], p[2]) - centre_mm_) / 1000.0;
  reading.velocity_m_s = m * Eigen::Vector3d(v[0], v[1], v[2]) / 1000.0;
  reading.buttons = static_cast<std::uint32_t>(buttons) & 0x3u;  // HD_DEVICE_BUTTON_1, _2
  if (has_orientation_) {
    Eigen::Matrix3d r;
    for (int col = 0; col < 3; ++col)
      for (int row = 0; row < 3; ++row) r(row, col) = t[col * 4 + row];  // column-major
    reading.orientation = Eigen::Quaterniond(m * r * m.transpose()).normalized();
    reading.angular_velocity_rad_s = m * Eigen::Vector3d(w[0], w[1], w[2]);
    reading.has_orientation = reading.orientation.coeffs().allFinite();
    if (!reading.has_orientation) reading.orientation = Eigen::Quaterniond::Identity();
  }
  const bool finite = reading.position_m.allFinite() && reading.velocity_m_s.allFinite();

  lock.lock();
  if (fault_code != kHdSuccess || !finite) {
    // Any HD error (a device fault, a lost connection, an exceeded limit): forces off for good.
    api_->hdDisable(kForceOutput);
    forces_on_ = false;
    faulted_ = true;
    fault_ = fault_code != kHdSuccess ? errorText(fault_code) : "non-finite position or velocity";
    return kCallbackDone;
  }
  latest_ = reading;
  have_reading_ = true;
  return kCallbackContinue;
}

unsigned int TouchDevice::stopCallback(void* self) {
  auto* device = static_cast<TouchDevice*>(self);
  const double zero[3] = {0.0, 0.0, 0.0};
  device->api_->hdBeginFrame(device->handle_);
  device->api_->hdSetDoublev(kCurrentForce, zero);
  if (device->specs_.renders_torque) device->api_->hdSetDoublev(kCurrentTorque, zero);
  device->api_->hdEndFrame(device->handle_);
  device->api_->hdDisable(kForceOutput);
  return kCallbackDone;
}

void TouchDevice::close() {
  if (!open_) return;
  bool faulted = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    software_enabled_ = false;  // the servo renders nothing from now on
    faulted = faulted_;
  }
  api_->hdUnschedule(servo_handle_);
  if (!faulted) api_->hdScheduleSynchronous(&TouchDevice::stopCallback, this, kMaxPriority);
  api_->hdStopScheduler();
  api_->hdDisable(kForceOutput);
  api_->hdDisableDevice(handle_);
  drainErrors();
  handle_ = kHdInvalidHandle;
  open_ = false;
  std::lock_guard<std::mutex> lock(mutex_);
  forces_on_ = false;
  software_enabled_ = true;
}

DeviceReading TouchDevice::read() {
  std::string fault;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!open_) return DeviceReading{};
    if (!faulted_) return latest_;
    if (!fault_logged_) fault = fault_;
    fault_logged_ = true;
  }
  if (!fault.empty())
    spdlog::error("{}: device error, forces off until it is opened again: {}", who(), fault);
  return DeviceReading{};
}

void TouchDevice::commandForce(const Eigen::Vector3d& force_n) {
  commandWrench(force_n, Eigen::Vector3d::Zero());
}

void TouchDevice::commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) {
  Eigen::Vector3d f = force_n.allFinite() ? force_n : Eigen::Vector3d::Zero();
  if (f.norm() > specs_.max_force_n) f *= specs_.max_force_n / f.norm();
  Eigen::Vector3d t =
      specs_.renders_torque && torque_nm.allFinite() ? torque_nm : Eigen::Vector3d::Zero();
  if (t.norm() > specs_.max_torque_nm) t *= specs_.max_torque_nm / t.norm();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!open_ || faulted_) return;
  // F_h -> HD: the inverse rotation, for the torque (an axial vector of a proper rotation) alike.
  command_hd_ = hdToFh().transpose() * f;
  torque_hd_ = hdToFh().transpose() * t * 1000.0;
  commanded_ = true;
  ticks_since_command_ = 0;
}

void TouchDevice::enableForces(bool enable) {
  std::lock_guard<std::mutex> lock(mutex_);
  software_enabled_ = enable;
}

DeviceStatus TouchDevice::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!open_ || faulted_) return {false, ForceOffCause::kDisconnected};
  if (!software_enabled_) return {false, ForceOffCause::kSoftware};
  if (!forces_on_) return {false, ForceOffCause::kWatchdog};
  return {true, ForceOffCause::kNone};
}

std::string TouchDevice::faultMessage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fault_;
}

std::string TouchDevice::name() const {
  return options_.device_name.empty() ? "touch" : "touch:" + options_.device_name;
}

}  // namespace tether
