// tether_bridge in a real-time session (sim_robot, robot_server, operator_station over DDS on
// domain 229), judged by clients nobody here wrote: the official @foxglove/ws-protocol client
// (js/bridge_client.js) and the official MCAP reader @mcap/core (js/read_mcap.js). Checks: every
// schema parses and the first message of each channel fits it; /tf equals model_info's frame
// positions for the same joint state to 1e-9 m; wrench and status values equal what the robot
// published (this test's own DDS readers); message rates; a client that stops reading for 5 s
// costs the bridge a bounded memory and does not delay the other client's /tf beyond 100 ms; bad
// clients are told why and the others are unaffected; the recording holds per channel exactly what
// the bridge published. Label integration, RUN_SERIAL (real time).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "protocol/dds.hpp"
#include "test/bridge/observation_configuration.hpp"
#include "test/bridge/session_util.hpp"
#include "test/protocol/child_process.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

using nlohmann::json;
using test::capture;
using test::ChildProcess;
using test::readJson;
using test::readText;
using test::shell;

constexpr int kDomain = 229;
constexpr int kPort = 18229;
const std::string kUrdf =
    std::string(TETHER_SOURCE_DIR) + "/deploy/robots/quadruped_manipulator.urdf";

/// The environment prefix of the bridge's command, so that its resident memory is its live memory
/// in the sanitizer build too: AddressSanitizer keeps freed blocks in a quarantine (256 MB by
/// default) before it reuses them, so the bridge's RSS would grow by every message it frees while
/// a client stalls (+100 MB where the bound is 8 MB). With no quarantine freed blocks are reused at
/// once, as with the ordinary allocator. Other builds ignore the variable.
std::string withoutAsanQuarantine() {
  const char* given = std::getenv("ASAN_OPTIONS");
  std::string options = given != nullptr && *given != '\0' ? std::string(given) + ":" : "";
  options += "quarantine_size_mb=0:thread_local_quarantine_size_kb=0";
  return "env ASAN_OPTIONS='" + options + "' ";
}

/// Resident memory of a process [bytes] (VmRSS), 0 when it is gone.
double rssBytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) * 1024.0;
  }
  return 0.0;
}

/// The wall clock, in seconds since the epoch (the bridge's time base).
double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

const char* modeName(tether_RobotMode mode) {
  return mode == tether_ROBOT_MODE_RUNNING ? "running"
         : mode == tether_ROBOT_MODE_HOLD  ? "hold"
                                           : "fault";
}

/// What the robot published, as this test's own DDS readers received it.
struct Published {
  std::mutex mutex;
  std::map<std::uint64_t, tether_WrenchFeedback> wrench;
  std::map<std::uint64_t, tether_RobotStatus> status;
  std::map<std::uint64_t, tether_RobotObservation> observed;
};

TEST(BridgeSession, OfficialClientsSeeTheRobotAsItPublished) {
  const std::string dir = std::string(TETHER_SOURCE_DIR) + "/build/test-output-bridge";
  std::filesystem::create_directories(dir);
  const std::string mcap = dir + "/session.mcap";
  std::filesystem::remove(mcap);
  const std::string js = std::string(TETHER_SOURCE_DIR) + "/test/bridge/js/";
  const std::string url = "ws://127.0.0.1:" + std::to_string(kPort);
  const std::string domain = std::to_string(kDomain);

  Participant participant(kDomain);
  Topic<tether_WrenchFeedback> wrench_topic(participant, "sim");
  Topic<tether_RobotStatus> status_topic(participant, "sim");
  Reader<tether_WrenchFeedback> wrench_reader(participant, wrench_topic);
  Reader<tether_RobotStatus> status_reader(participant, status_topic);
  Topic<tether_RobotObservation> observed_topic(participant, "sim");
  Reader<tether_RobotObservation> observed_reader(participant, observed_topic);
  Published published;
  ReceiveThread receive(participant);
  receive.add(wrench_reader, [&](const tether_WrenchFeedback& w, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(published.mutex);
    published.wrench[w.seq] = w;
  });
  receive.add(status_reader, [&](const tether_RobotStatus& s, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(published.mutex);
    published.status[s.seq] = s;
  });
  receive.add(observed_reader, [&](const tether_RobotObservation& o, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(published.mutex);
    published.observed[o.seq] = o;
  });
  receive.start();

  ChildProcess sim(
      {"/bin/sh", "-c",
       shell(std::string(TETHER_SIM_ROBOT_EXE) + " --dds --domain " + domain + " --robot-name sim",
             dir + "/sim_robot.out", dir + "/sim_robot.log")});
  ChildProcess server({"/bin/sh", "-c",
                       shell(std::string(TETHER_ROBOT_SERVER_EXE) + " --sim dds --domain " + domain,
                             dir + "/robot_server.out", dir + "/robot_server.log")});
  const double session_start = wallSeconds();
  ChildProcess bridge({"/bin/sh", "-c",
                       shell(withoutAsanQuarantine() + TETHER_BRIDGE_EXE + " --domain " + domain +
                                 " --port " + std::to_string(kPort) + " --urdf " + kUrdf +
                                 " --record " + mcap + " --duration 24 --json",
                             dir + "/bridge.json", dir + "/bridge.log")});
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ASSERT_TRUE(bridge.running()) << readText(dir + "/bridge.log");

  // The watching client for 17 s; the stalling one from the start (stops reading 1.5 .. 6.5 s);
  // the operator from 1 s; the bad clients from 8 s.
  ChildProcess watch({"node", js + "bridge_client.js", "--url", url, "--out", dir + "/watch.json",
                      "--seconds", "17", "--mode", "watch"},
                     true, dir + "/watch.log");
  ChildProcess stall({"node", js + "bridge_client.js", "--url", url, "--out", dir + "/stall.json",
                      "--mode", "stall", "--stall-after", "1.5", "--stall-for", "5"},
                     true, dir + "/stall.log");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ChildProcess op({"/bin/sh", "-c",
                   shell(std::string(TETHER_OPERATOR_STATION_EXE) + " --link dds --domain " +
                             domain + " --device sim --motion circle --duration 14",
                         dir + "/operator.out", dir + "/operator.log")});
  // The bridge's memory while the stalled client does not read (it stalls from 1.5 s to 6.5 s).
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const double rss_at_stall = rssBytes(bridge.pid());
  double rss_max = rss_at_stall;
  for (int i = 0; i < 50; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    rss_max = std::max(rss_max, rssBytes(bridge.pid()));
  }
  ChildProcess bad({"node", js + "bridge_client.js", "--url", url, "--out", dir + "/bad.json",
                    "--mode", "bad", "--crowd", "100"},
                   true, dir + "/bad.log");
  EXPECT_EQ(stall.wait(30.0), 0) << readText(dir + "/stall.log");
  EXPECT_EQ(bad.wait(40.0), 0) << readText(dir + "/bad.log");
  EXPECT_EQ(watch.wait(30.0), 0) << readText(dir + "/watch.log");
  EXPECT_EQ(op.wait(30.0), 0) << readText(dir + "/operator.log");
  // The robot server stops before the bridge does: its estimate stops, sim_robot's state goes on,
  // and the bridge falls back to the state for /tf.
  server.terminate();
  EXPECT_EQ(server.wait(15.0), 0) << readText(dir + "/robot_server.log");
  EXPECT_EQ(bridge.wait(30.0), 0) << readText(dir + "/bridge.log");
  const double session_end = wallSeconds();
  sim.terminate();
  EXPECT_EQ(sim.wait(15.0), 0) << readText(dir + "/sim_robot.log");
  receive.stop();

  const json counts = readJson(dir + "/bridge.json");
  const json w = readJson(dir + "/watch.json");
  const json st = readJson(dir + "/stall.json");
  const json b = readJson(dir + "/bad.json");
  ASSERT_TRUE(w.is_object() && st.is_object() && b.is_object() && counts.is_object());
  std::printf("bridge: %s\n", counts.dump().c_str());

  // Schemas: the well-known ones by name, each parsed (by the client) and each channel's first
  // message valid against its schema.
  EXPECT_EQ(w["serverInfo"]["op"], "serverInfo");
  EXPECT_EQ(w["channels"]["/tf"]["schemaName"], "foxglove.FrameTransforms");
  EXPECT_EQ(w["channels"]["/log"]["schemaName"], "foxglove.Log");
  EXPECT_EQ(w["channels"]["/wrench_arrow"]["schemaName"], "foxglove.SceneUpdate");
  EXPECT_EQ(w["channels"].size(), 13u);
  for (const char* topic : {"/tf", "/joint_states", "/wrench", "/wrench_arrow", "/target",
                            "/status", "/link_stats", "/control", "/log", "/robot_description",
                            "/ee_reference", "/operator_force", "/operator_force_arrow"}) {
    ASSERT_TRUE(w["topics"].contains(topic)) << topic << " got no message";
    EXPECT_EQ(w["topics"][topic]["schema_ok"], true) << topic << ": " << w["topics"][topic];
  }
  EXPECT_EQ(w["statuses"].size(), 0u) << w["statuses"];  // the good client was never told off
  EXPECT_EQ(w["robot_description_bytes"], readText(kUrdf).size());

  // Rates seen by the watching client over its 17 s (the bridge's defaults: 50, 100, status 20).
  auto rate = [&](const char* topic) {
    const json& t = w["topics"][topic];
    return (t["count"].get<double>() - 1.0) /
           (t["last_s"].get<double>() - t["first_s"].get<double>());
  };
  std::printf(
      "rates [Hz]: /tf %.1f, /joint_states %.1f, /wrench %.1f, /target %.1f, /status %.1f\n",
      rate("/tf"), rate("/joint_states"), rate("/wrench"), rate("/target"), rate("/status"));
  EXPECT_GT(rate("/tf"), 30.0);
  EXPECT_LT(rate("/tf"), 52.0);
  EXPECT_NEAR(rate("/joint_states"), rate("/tf"), 1.0);
  EXPECT_GT(rate("/wrench"), 50.0);
  EXPECT_LT(rate("/wrench"), 102.0);
  EXPECT_GT(rate("/status"), 10.0);
  EXPECT_LT(rate("/status"), 25.0);

  // With the robot server running, /tf came from its estimate; after it stopped, from sim_robot's
  // state (said in the log and the bridge's counts).
  std::printf("/tf source: %s\n", counts["tf_source"].dump().c_str());
  EXPECT_GT(counts["tf_source"]["observed"].get<int>(), 500);
  EXPECT_GT(counts["tf_source"]["state"].get<int>(), 0);
  EXPECT_EQ(counts["tf_source"]["last"], "state");
  EXPECT_NE(readText(dir + "/bridge.log").find("/tf and /joint_states from the driver's state"),
            std::string::npos)
      << readText(dir + "/bridge.log");
  // Those of the operator's time came while the server was up: from its estimate, whose
  // configuration /joint_states carries as the server published it (this test's reader, by seq),
  // so that /tf below is the model's forward kinematics of the estimate.
  std::size_t estimates_matched = 0;
  for (const json& pair : w["pairs"]) {
    bool with_x_d = false;
    for (const json& t : pair["tf"]["transforms"]) with_x_d |= t["child_frame_id"] == "x_d";
    if (with_x_d) {
      EXPECT_EQ(pair["joint_states"]["source"], "observed");
    }
    if (pair["joint_states"]["source"] != "observed") continue;
    std::lock_guard<std::mutex> lock(published.mutex);
    const auto it = published.observed.find(pair["joint_states"]["seq"].get<std::uint64_t>());
    if (it == published.observed.end()) continue;  // this test's reader missed it
    const std::vector<double> estimate = test::configurationOf(it->second);
    const json& q = pair["joint_states"]["q"];
    ASSERT_EQ(q.size(), estimate.size());
    for (std::size_t k = 0; k < estimate.size(); ++k) {
      EXPECT_NEAR(q[k].get<double>(), estimate[k], 1e-12) << "coordinate " << k;
    }
    ++estimates_matched;
  }
  std::printf("/joint_states: %zu pairs matched to the server's estimate by seq\n",
              estimates_matched);
  EXPECT_GE(estimates_matched, 2u);

  // /tf against model_info for the same state, every link, to 1e-9 m.
  ASSERT_GE(w["pairs"].size(), 4u);
  std::size_t with_target = 0;
  for (const json& pair : w["pairs"]) {
    const std::string q =
        test::commaSeparated(pair["joint_states"]["q"].get<std::vector<double>>());
    const std::string text = capture(std::string(TETHER_MODEL_INFO_EXE) + " --urdf " + kUrdf +
                                     " --base floating --q " + q);
    const json info = json::parse(text, nullptr, false);
    ASSERT_FALSE(info.is_discarded()) << text.substr(0, 400);
    std::map<std::string, json> tf;
    for (const json& t : pair["tf"]["transforms"]) tf[t["child_frame_id"]] = t;
    std::size_t frames = 0;
    double worst = 0.0;
    for (const auto& [name, frame] : info["frames"].items()) {
      ASSERT_TRUE(tf.count(name)) << "/tf has no frame " << name;
      const json& p = tf[name]["translation"];
      const double d[3] = {p["x"].get<double>() - frame["position"][0].get<double>(),
                           p["y"].get<double>() - frame["position"][1].get<double>(),
                           p["z"].get<double>() - frame["position"][2].get<double>()};
      for (const double e : d) worst = std::max(worst, std::abs(e));
      EXPECT_EQ(tf[name]["parent_frame_id"], "world");
      ++frames;
    }
    std::printf("/tf vs model_info: %zu frames, largest position difference %.3g m\n", frames,
                worst);
    EXPECT_LT(worst, 1e-9);
    EXPECT_GT(frames, 20u);
    with_target += tf.count("x_d");
  }
  EXPECT_GE(with_target, 2u) << "no /tf with the operator's target x_d";

  // Wrench and status values equal what the robot published (by sequence number).
  {
    std::lock_guard<std::mutex> lock(published.mutex);
    std::size_t matched = 0;
    for (const json& m : w["wrench"]) {
      const auto it = published.wrench.find(m["seq"].get<std::uint64_t>());
      if (it == published.wrench.end()) continue;
      ++matched;
      const tether_WrenchFeedback& p = it->second;
      EXPECT_EQ(m["force"]["x"].get<double>(), p.force_world[0]);
      EXPECT_EQ(m["force"]["y"].get<double>(), p.force_world[1]);
      EXPECT_EQ(m["force"]["z"].get<double>(), p.force_world[2]);
      EXPECT_EQ(m["torque"]["z"].get<double>(), p.torque_world[2]);
      EXPECT_EQ(m["applied_target_seq"].get<std::uint64_t>(), p.applied_target_seq);
    }
    std::printf("wrench: %zu messages, %zu matched to the robot's by seq\n", w["wrench"].size(),
                matched);
    EXPECT_GT(matched, 0.8 * w["wrench"].size());
    std::size_t status_matched = 0;
    for (const json& m : w["status"]) {
      const auto it = published.status.find(m["seq"].get<std::uint64_t>());
      if (it == published.status.end()) continue;
      ++status_matched;
      const tether_RobotStatus& p = it->second;
      EXPECT_EQ(m["mode"], modeName(p.mode));
      EXPECT_EQ(m["mpc_rate_hz"].get<double>(), p.mpc_rate_hz);
      EXPECT_EQ(m["policy_age_s"].get<double>(), p.policy_age_s);
      EXPECT_EQ(m["message"], std::string(p.message));
      EXPECT_EQ(m["control_holder"], std::string(p.control_holder));
    }
    EXPECT_GT(status_matched, 0.9 * w["status"].size());
  }
  // The log told the operator's arrival: control acquired, the robot running.
  std::string log;
  for (const json& m : w["log"]) {
    log += m["message"].get<std::string>();
    log += '\n';
  }
  EXPECT_NE(log.find("control acquired: held by"), std::string::npos) << log;
  EXPECT_NE(log.find("robot running"), std::string::npos) << log;

  // The stalled client: nothing arrived while it did not read, everything resumed after, and the
  // bridge's memory stayed within a bound; the other client's /tf was never late by 100 ms.
  EXPECT_EQ(st["during"], 0);
  EXPECT_GT(st["after"].get<int>(), 0);
  EXPECT_EQ(st["open"], true);
  EXPECT_GT(counts["replaced"].get<double>(), 0.0);  // its slots were overwritten, not queued
  std::printf("bridge RSS: %.1f MB at the stall, at most %.1f MB during it\n", rss_at_stall / 1e6,
              rss_max / 1e6);
  EXPECT_LT(rss_max - rss_at_stall, 8e6);
  // Judged on the 99th percentile: on this shared two-core machine one scheduling hiccup of the
  // client or the bridge may exceed 100 ms whatever the other client does (the maximum is printed).
  std::vector<double> in_stall, outside;
  for (const json& d : w["tf"]["delays_ms"]) {
    const double t = d[0].get<double>(), delay = d[1].get<double>();
    const bool stalled =
        t >= st["stall_start_s"].get<double>() && t <= st["stall_end_s"].get<double>();
    (stalled ? in_stall : outside).push_back(delay);
  }
  auto percentile = [](std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(p * (v.size() - 1))];
  };
  std::printf(
      "/tf delay [ms] while the other client stalled: median %.1f, p99 %.1f, max %.1f (%zu "
      "messages); otherwise median %.1f, p99 %.1f, max %.1f; largest gap %.1f ms\n",
      percentile(in_stall, 0.5), percentile(in_stall, 0.99), percentile(in_stall, 1.0),
      in_stall.size(), percentile(outside, 0.5), percentile(outside, 0.99),
      percentile(outside, 1.0), w["tf"]["max_gap_ms"].get<double>());
  EXPECT_GT(in_stall.size(), 150u);  // /tf kept flowing to this client during the stall
  EXPECT_LT(percentile(in_stall, 0.99), 100.0);

  // Bad clients: each told why in a status of level error, its connection still serving.
  const std::map<std::string, std::string> said = {
      {"malformed JSON", "must be a JSON object"},
      {"unknown op", "op 'launchRocket' is not supported"},
      {"unknown channel", "channel 999999 is not advertised"},
      {"no op", "needs a string 'op'"},
      {"binary data", "binary frames"}};
  ASSERT_EQ(b["cases"].size(), said.size());
  for (const json& c : b["cases"]) {
    const std::string name = c["name"];
    ASSERT_EQ(c["statuses"].size(), 1u) << name << ": " << c["statuses"];
    EXPECT_EQ(c["statuses"][0]["level"], 2) << name;
    EXPECT_NE(c["statuses"][0]["message"].get<std::string>().find(said.at(name)), std::string::npos)
        << name << ": " << c["statuses"][0]["message"];
    EXPECT_EQ(c["open_after"], true) << name;
    EXPECT_EQ(c["got_message_after"], true) << name;
  }
  EXPECT_EQ(b["no_subprotocol"]["status"], 400);
  EXPECT_NE(b["no_subprotocol"]["body"].get<std::string>().find("foxglove.websocket.v1"),
            std::string::npos);
  EXPECT_EQ(b["sdk_subprotocol"]["protocol"], "foxglove.sdk.v1");
  EXPECT_EQ(b["sdk_subprotocol"]["first_op"], "serverInfo");
  // 100 at once: the watching client holds one of the 16 places; 15 served, 85 refused in words.
  std::printf("crowd: %s\n", b["crowd"].dump().c_str());
  EXPECT_EQ(b["crowd"]["served"], 15);
  EXPECT_EQ(b["crowd"]["refused"], 85);
  EXPECT_NE(b["crowd"]["refused_message"].get<std::string>().find("too many clients"),
            std::string::npos);

  // The recording, by the official reader: per channel, exactly what the bridge published.
  const std::string reader = capture("node " + js + "read_mcap.js " + mcap + " --expect '" +
                                     counts["published"].dump() + "'; echo rc=$?");
  std::printf("mcap: %s", reader.c_str());
  EXPECT_NE(reader.find("rc=0"), std::string::npos) << reader;
  EXPECT_NE(reader.find("\"compression\":\"zstd\""), std::string::npos) << reader;
  EXPECT_GT(counts["published"]["/tf"].get<int>(), 500);
  // One time base: every message, the latched /robot_description included, is logged within the
  // bridge's session on the wall clock (a player's timeline is the session, not 1970 onwards).
  const std::size_t brace = reader.find('{');
  ASSERT_NE(brace, std::string::npos) << reader;
  const json read = json::parse(reader.substr(brace, reader.rfind('}') - brace + 1));
  const double start = read["start_time_s"].get<double>(), end = read["end_time_s"].get<double>();
  std::printf("recording: log times %.3f .. %.3f s (%.3f s), the session %.3f .. %.3f s\n", start,
              end, end - start, session_start, session_end);
  EXPECT_GE(start, session_start);
  EXPECT_LE(end, session_end);
  EXPECT_LE(end - start, session_end - session_start + 1.0);
  EXPECT_GT(end - start, 15.0);  // the bridge ran 22 s and recorded while the session ran
}

}  // namespace
}  // namespace tether
