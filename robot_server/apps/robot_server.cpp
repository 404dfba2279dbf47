// robot_server: the robot-side daemon for a robot over DDS (a hardware driver, or `sim_robot
// --dds`, speaking the same topics). Hosts the MPC thread and the whole-body controller, applies
// each received operator target through the policy's K_aug at the WBC rate, streams the wrench
// back and publishes its status. SIGINT/SIGTERM: the robot is put on hold first, then everything
// stops. Lines on standard input are the robot-side operator's console: `grant <operator_id>`,
// `revoke`, `status`. robot_server_sim is the same daemon with the simulator in its process.
//
//   robot_server --sim dds --mode augmented        # against `sim_robot --dds` or a driver
//   robot_server --sim dds --robot arm_fixed_base --duration 20 --record out/robot.csv

#include "robot_server/daemon/daemon.hpp"

int main(int argc, char** argv) {
  return tether::daemonMain(argc, argv,
                            "robot_server: MPC + whole-body controller daemon of Tether", {});
}
