#pragma once
// A WebSocket server on one thread: non-blocking TCP sockets under poll(2), websocketpp's protocol
// layer over them (its iostream transport), and a byte count of what each client has not yet read,
// so the caller decides what to send to a slow client instead of queueing without bound.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tether::ws {

using ClientId = std::uint64_t;

/// The listening socket cannot be opened; the message names the address.
class WsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WsOptions {
  std::string bind = "127.0.0.1";
  int port = 8765;  // 0: any free port (port() says which)
  // Accepted subprotocols, the client's first match wins; a client offering none is refused
  // (HTTP 400 naming them).
  std::vector<std::string> subprotocols;
  std::size_t max_clients = 16;             // open connections served; more are told why and closed
  std::size_t max_message_bytes = 1 << 20;  // a larger client message closes its connection
  double handshake_timeout_s = 5.0;         // a socket not upgraded by then is closed
  std::size_t socket_send_buffer = 64 * 1024;  // SO_SNDBUF of each client socket (0: the kernel's)
};

struct WsHandlers {
  std::function<void(ClientId, const std::string& subprotocol, const std::string& peer)> open;
  std::function<void(ClientId, const std::string& payload)> text;
  std::function<void(ClientId, const std::string& payload)> binary;
  std::function<void(ClientId)> close;  // after open only
  // A connection over max_clients, before it is closed: the text to send it (a status message).
  std::function<std::string(std::size_t open_clients)> refuse;
};

class WsServer {
 public:
  /// Binds and listens. Throws WsError naming bind:port.
  WsServer(WsOptions options, WsHandlers handlers);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  /// Accepts, reads and writes for up to timeout_ms, calling the handlers on this thread.
  void poll(int timeout_ms);

  /// Queues a text or binary frame; false when the client is gone.
  bool sendText(ClientId client, const std::string& payload);
  bool sendBinary(ClientId client, const void* data, std::size_t size);
  /// Closes with a WebSocket close code and reason.
  void close(ClientId client, std::uint16_t code, const std::string& reason);

  /// Bytes queued for the client that its socket has not taken yet (0 for an unknown client).
  std::size_t pendingBytes(ClientId client) const;
  /// Open (upgraded) connections.
  std::size_t openClients() const;
  /// Sockets of every kind (handshaking, open, closing).
  std::size_t sockets() const;
  int port() const;
  std::uint64_t refusedClients() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tether::ws
