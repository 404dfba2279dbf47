/* Tether haptic device plugin ABI, versions 1 and 2.
 *
 * A vendor backend (Force Dimension SDK, OpenHaptics, ...) is a shared library exporting
 *     const tether_haptic_plugin_v2* tether_haptic_plugin_v2_entry(void);   (6 DoF: orientation
 *                                                                            and torque)
 * or  const tether_haptic_plugin_v1* tether_haptic_plugin_v1_entry(void);   (position and force)
 * and is loaded with `operator_station --device plugin:/path/libmy_device.so[?options]`. A library
 * exporting both is used through version 2. Plain C, no exceptions across the boundary, SI units,
 * device frame F_h (x forward away from the operator, y left, z up). Functions returning int
 * return 0 on success and otherwise write a NUL-terminated message into error (at most error_size
 * bytes). Every function is called from the haptic loop's thread only; read() and
 * command_force() / command_wrench() are called once per tick (1 kHz) and must not block.
 * Every function of the table must be set (a NULL one is refused at load), and get_specs()'s
 * limits finite and >= 0 (refused at open). read() failing, or a reading that is not finite or
 * whose orientation is not a unit quaternion, is a fault: the station calls enable_forces(0),
 * commands zero and reads no more until it opens the device again.
 */
#ifndef TETHER_HAPTIC_DEVICE_PLUGIN_H
#define TETHER_HAPTIC_DEVICE_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The version 1 table's abi_version (its name kept, so version-1 plugins build unchanged). */
#define TETHER_HAPTIC_PLUGIN_ABI_VERSION 1u
#define TETHER_HAPTIC_PLUGIN_V2_ABI_VERSION 2u

/* Why forces are off, as in operator_station's ForceOffCause. */
enum tether_force_off_cause {
  TETHER_FORCE_ON = 0,
  TETHER_FORCE_OFF_BUTTON = 1,
  TETHER_FORCE_OFF_WATCHDOG = 2,
  TETHER_FORCE_OFF_OVER_SPEED = 3,
  TETHER_FORCE_OFF_SOFTWARE = 4,
  TETHER_FORCE_OFF_DISCONNECTED = 5
};

typedef struct tether_haptic_specs {
  double max_force_n;
  double workspace_radius_m;
  double max_stiffness_n_per_m;
  double max_damping_ns_per_m;
  int32_t button_count;
  int32_t renders_force; /* 0 or 1 */
} tether_haptic_specs;

typedef struct tether_haptic_state {
  double position_m[3];
  double velocity_m_s[3];
  uint32_t buttons;        /* bit i: button i pressed */
  int32_t forces_enabled;  /* 0 or 1 */
  int32_t force_off_cause; /* enum tether_force_off_cause */
} tether_haptic_state;

typedef struct tether_haptic_plugin_v1 {
  uint32_t abi_version; /* TETHER_HAPTIC_PLUGIN_ABI_VERSION */
  const char* name;
  /* options: the text after '?' in the device string ("" when none). NULL on failure. */
  void* (*create)(const char* options, char* error, size_t error_size);
  void (*destroy)(void* device);
  int (*open)(void* device, char* error, size_t error_size);
  void (*close)(void* device);
  /* time_s: the operator station's clock, seconds since open. */
  int (*read)(void* device, double time_s, tether_haptic_state* out, char* error,
              size_t error_size);
  void (*command_force)(void* device, const double force_n[3]);
  void (*enable_forces)(void* device, int32_t enable);
  void (*get_specs)(void* device, tether_haptic_specs* out);
} tether_haptic_plugin_v1;

typedef const tether_haptic_plugin_v1* (*tether_haptic_plugin_v1_entry_fn)(void);
#define TETHER_HAPTIC_PLUGIN_V1_ENTRY "tether_haptic_plugin_v1_entry"

/* Version 2: version 1's fields, and the handle's orientation and the torque. */
typedef struct tether_haptic_specs_v2 {
  tether_haptic_specs base;
  double max_torque_nm;   /* continuous torque the device can render (0: none) */
  int32_t renders_torque; /* 0 or 1: command_wrench's torque reaches the handle */
} tether_haptic_specs_v2;

typedef struct tether_haptic_state_v2 {
  tether_haptic_state base;
  int32_t has_orientation;          /* 0: the two fields below are ignored */
  double orientation_wxyz[4];       /* the handle in F_h, a unit quaternion (w, x, y, z) */
  double angular_velocity_rad_s[3]; /* the handle's, in F_h */
} tether_haptic_state_v2;

typedef struct tether_haptic_plugin_v2 {
  uint32_t abi_version; /* TETHER_HAPTIC_PLUGIN_V2_ABI_VERSION */
  const char* name;
  void* (*create)(const char* options, char* error, size_t error_size);
  void (*destroy)(void* device);
  int (*open)(void* device, char* error, size_t error_size);
  void (*close)(void* device);
  int (*read)(void* device, double time_s, tether_haptic_state_v2* out, char* error,
              size_t error_size);
  /* Force (N) and torque (N m) in F_h; a device without torque rendering ignores the torque. */
  void (*command_wrench)(void* device, const double force_n[3], const double torque_nm[3]);
  void (*enable_forces)(void* device, int32_t enable);
  void (*get_specs)(void* device, tether_haptic_specs_v2* out);
} tether_haptic_plugin_v2;

typedef const tether_haptic_plugin_v2* (*tether_haptic_plugin_v2_entry_fn)(void);
#define TETHER_HAPTIC_PLUGIN_V2_ENTRY "tether_haptic_plugin_v2_entry"

#ifdef __cplusplus
}
#endif

#endif /* TETHER_HAPTIC_DEVICE_PLUGIN_H */
