// The hub's latest-value slots and event queues against a raw WebSocket client written here
// (RFC 6455 framing): a client that does not read costs the bridge at most its bound of unsent
// bytes plus one frame, the messages it missed were replaced (counted), and what it reads at last
// ends with the newest one; an event channel (the log) delivers every message in order, and beyond
// its bound drops the oldest (counted). No timing: the test counts bytes and messages.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "bridge/channel_hub.hpp"

namespace tether::bridge {
namespace {

class RawClient {
 public:
  explicit RawClient(int port, int receive_buffer) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof(receive_buffer));
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  }
  ~RawClient() { ::close(fd_); }
  bool connected() const { return connected_; }
  int fd() const { return fd_; }

  void sendRaw(const std::string& bytes) {
    ASSERT_EQ(::send(fd_, bytes.data(), bytes.size(), 0), static_cast<ssize_t>(bytes.size()));
  }
  /// A masked text frame (a client must mask).
  void sendText(const std::string& text) {
    std::string f;
    f.push_back(static_cast<char>(0x81));
    ASSERT_LT(text.size(), 126u);
    f.push_back(static_cast<char>(0x80 | text.size()));
    const char mask[4] = {0x12, 0x34, 0x56, 0x78};
    f.append(mask, 4);
    for (std::size_t i = 0; i < text.size(); ++i) f.push_back(text[i] ^ mask[i % 4]);
    sendRaw(f);
  }
  /// Appends whatever the socket holds now to buffer_; false at EOF.
  bool drain() {
    char chunk[65536];
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) return true;
      const ssize_t n = ::recv(fd_, chunk, sizeof(chunk), 0);
      if (n <= 0) return false;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  /// Splits buffer_ into server frames (unmasked), after the HTTP response.
  std::vector<std::pair<int, std::string>> frames() {
    std::vector<std::pair<int, std::string>> out;
    std::size_t at = buffer_.find("\r\n\r\n");
    if (at == std::string::npos) return out;
    at += 4;
    while (at + 2 <= buffer_.size()) {
      const int opcode = buffer_[at] & 0x0f;
      std::uint64_t len = static_cast<unsigned char>(buffer_[at + 1]) & 0x7f;
      std::size_t header = 2;
      if (len == 126) {
        len = (std::uint64_t(static_cast<unsigned char>(buffer_[at + 2])) << 8) |
              static_cast<unsigned char>(buffer_[at + 3]);
        header = 4;
      } else if (len == 127) {
        len = 0;
        for (int i = 0; i < 8; ++i)
          len = (len << 8) | static_cast<unsigned char>(buffer_[at + 2 + i]);
        header = 10;
      }
      if (at + header + len > buffer_.size()) break;
      out.emplace_back(opcode, buffer_.substr(at + header, len));
      at += header + len;
    }
    return out;
  }
  const std::string& received() const { return buffer_; }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string buffer_;
};

const char kUpgrade[] =
    "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
    "Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n";

/// Upgrades client's connection and subscribes it to channels 1, 2, ... as subscriptions 7, 8, ...
void connectAndSubscribe(ChannelHub& hub, RawClient& client, int channels) {
  ASSERT_TRUE(client.connected());
  client.sendRaw(kUpgrade);
  for (int i = 0; i < 200 && client.frames().size() < 2; ++i) {
    hub.poll(5);
    client.drain();
  }
  ASSERT_EQ(client.frames().size(), 2u) << client.received();
  std::string list;
  for (int c = 1; c <= channels; ++c) {
    if (!list.empty()) list += ',';
    list += "{\"id\":" + std::to_string(6 + c) + ",\"channelId\":" + std::to_string(c) + "}";
  }
  client.sendText("{\"op\":\"subscribe\",\"subscriptions\":[" + list + "]}");
  for (int i = 0; i < 20; ++i) hub.poll(1);
}

/// The messageData frames client holds: (subscription, the payload's integer after "{\"i\":").
std::vector<std::pair<std::uint32_t, int>> messages(RawClient& client) {
  std::vector<std::pair<std::uint32_t, int>> out;
  for (const auto& [opcode, payload] : client.frames()) {
    if (opcode != 2 || payload.size() < 13 || payload[0] != 0x01) continue;
    std::uint32_t subscription = 0;
    std::memcpy(&subscription, payload.data() + 1, 4);
    out.emplace_back(subscription, std::stoi(payload.substr(13 + 5)));
  }
  return out;
}

TEST(ChannelHub, AClientThatDoesNotReadCostsAtMostItsBoundAndGetsTheNewestAtLast) {
  HubOptions options;
  options.ws.port = 0;
  options.ws.socket_send_buffer = 8 * 1024;
  options.max_unsent_bytes = 64 * 1024;
  ChannelHub hub(options);
  const ChannelId channel = hub.addChannel("/big", ChannelSchema{"test.Big", "{}"});

  RawClient client(hub.port(), 8 * 1024);
  ASSERT_TRUE(client.connected());
  client.sendRaw(kUpgrade);
  for (int i = 0; i < 200 && client.frames().size() < 2; ++i) {
    hub.poll(5);
    client.drain();
  }
  ASSERT_NE(client.received().find("101 Switching Protocols"), std::string::npos)
      << client.received();
  ASSERT_NE(client.received().find("Sec-WebSocket-Protocol: foxglove.sdk.v1"), std::string::npos);
  const auto hello = client.frames();
  ASSERT_EQ(hello.size(), 2u);
  EXPECT_NE(hello[0].second.find("\"op\":\"serverInfo\""), std::string::npos);
  EXPECT_NE(hello[1].second.find("\"topic\":\"/big\""), std::string::npos);
  client.sendText(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})");
  for (int i = 0; i < 20; ++i) hub.poll(1);

  // 2000 messages of 8 KiB (16 MB) while the client reads nothing.
  const std::string filler(8 * 1024, 'x');
  std::size_t most_unsent = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    hub.publish(channel, 1000 + i, "{\"i\":" + std::to_string(i) + ",\"pad\":\"" + filler + "\"}");
    hub.poll(0);
    most_unsent = std::max(most_unsent, hub.maxUnsentBytes());
  }
  std::printf("unsent at most %zu bytes (bound %zu + one frame); %llu replaced, %llu sent\n",
              most_unsent, options.max_unsent_bytes,
              static_cast<unsigned long long>(hub.stats().replaced),
              static_cast<unsigned long long>(hub.stats().sent));
  EXPECT_LE(most_unsent, options.max_unsent_bytes + filler.size() + 64);
  EXPECT_GT(hub.stats().replaced, n * 9 / 10);
  // Each message was sent or replaced, but the newest: it waits in the slot.
  EXPECT_EQ(hub.stats().replaced + hub.stats().sent, static_cast<std::uint64_t>(n - 1));

  // Now it reads: what arrives is a subset in order, ending with the newest message.
  for (int i = 0; i < 400; ++i) {
    hub.poll(1);
    ASSERT_TRUE(client.drain());
  }
  int last = -1, count = 0;
  for (const auto& [opcode, payload] : client.frames()) {
    if (opcode != 2) continue;
    ASSERT_GE(payload.size(), 13u);
    EXPECT_EQ(payload[0], 0x01);  // messageData
    std::uint32_t subscription = 0;
    std::memcpy(&subscription, payload.data() + 1, 4);
    EXPECT_EQ(subscription, 7u);
    const int i = std::stoi(payload.substr(13 + 5));
    EXPECT_GT(i, last);
    last = i;
    ++count;
  }
  EXPECT_EQ(last, n - 1);
  EXPECT_EQ(static_cast<std::uint64_t>(count), hub.stats().sent);
}

TEST(ChannelHub, AnEventChannelDeliversEveryMessageInOrderAndDropsTheOldestBeyondItsBound) {
  HubOptions options;
  options.ws.port = 0;
  options.max_queued_events = 50;
  ChannelHub hub(options);
  const ChannelId state = hub.addChannel("/state", ChannelSchema{"test.State", "{}"});
  const ChannelId log = hub.addChannel("/log", ChannelSchema{"test.Log", "{}"}, Delivery::kEvents);
  RawClient client(hub.port(), 1 << 20);
  connectAndSubscribe(hub, client, 2);

  // Three log lines and three states between two feeds (one poll of the bridge's DDS readers):
  // every line arrives, in order; of the states only the newest.
  for (int i = 0; i < 3; ++i) {
    hub.publish(state, 1000 + i, "{\"i\":" + std::to_string(i) + "}");
    hub.publish(log, 1000 + i, "{\"i\":" + std::to_string(i) + "}");
  }
  for (int i = 0; i < 50; ++i) {
    hub.poll(1);
    ASSERT_TRUE(client.drain());
  }
  std::vector<int> lines, states;
  for (const auto& [subscription, i] : messages(client)) {
    (subscription == 8 ? lines : states).push_back(i);
  }
  EXPECT_EQ(lines, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(states, (std::vector<int>{2}));
  EXPECT_EQ(hub.stats().replaced, 2u);
  EXPECT_EQ(hub.stats().dropped, 0u);

  // 120 lines before the next feed: the bound keeps the newest 50, 70 dropped and counted.
  for (int i = 3; i < 123; ++i) hub.publish(log, 1000 + i, "{\"i\":" + std::to_string(i) + "}");
  EXPECT_EQ(hub.stats().dropped, 70u);
  for (int i = 0; i < 50; ++i) {
    hub.poll(1);
    ASSERT_TRUE(client.drain());
  }
  lines.clear();
  for (const auto& [subscription, i] : messages(client)) {
    if (subscription == 8) lines.push_back(i);
  }
  ASSERT_EQ(lines.size(), 3u + 50u);
  for (int k = 0; k < 50; ++k) EXPECT_EQ(lines[3 + k], 73 + k);
  EXPECT_EQ(hub.stats().sent, 1u + 3u + 50u);
}

}  // namespace
}  // namespace tether::bridge
