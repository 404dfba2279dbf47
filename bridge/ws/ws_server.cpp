#include "bridge/ws/ws_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>

#include <websocketpp/config/core.hpp>
#include <websocketpp/server.hpp>

namespace tether::ws {
namespace {

using Server = websocketpp::server<websocketpp::config::core>;

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A client socket this many open+handshaking over max_clients is closed without a word.
constexpr std::size_t kExtraSockets = 128;

}  // namespace

struct WsServer::Impl {
  struct Client {
    ClientId id = 0;
    int fd = -1;
    Server::connection_ptr con;
    std::string out;
    std::size_t out_at = 0;
    bool open = false;
    bool closing = false;  // websocketpp is done: close the socket once `out` is written
    bool dead = false;     // close the socket now
    double accepted_at = 0.0;
    std::string peer;
    std::size_t pending() const { return out.size() - out_at; }
  };

  WsOptions options;
  WsHandlers handlers;
  Server server;
  int listen_fd = -1;
  int port = 0;
  ClientId next_id = 1;
  std::map<ClientId, std::unique_ptr<Client>> clients;
  std::size_t open_count = 0;
  std::uint64_t refused = 0;

  Client* find(ClientId id) const {
    const auto it = clients.find(id);
    return it == clients.end() ? nullptr : it->second.get();
  }

  void listen() {
    listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    const std::string where = options.bind + ":" + std::to_string(options.port);
    if (listen_fd < 0) throw WsError("cannot open a socket for " + where + ": " + strerror(errno));
    const int one = 1;
    ::setsockopt(listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(options.port));
    if (::inet_pton(AF_INET, options.bind.c_str(), &addr.sin_addr) != 1) {
      ::close(listen_fd);
      throw WsError("--bind " + options.bind + " is not an IPv4 address");
    }
    if (::bind(listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
        ::listen(listen_fd, 128) != 0) {
      const std::string reason = strerror(errno);
      ::close(listen_fd);
      throw WsError("cannot listen on " + where + ": " + reason);
    }
    socklen_t len = sizeof(addr);
    ::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
  }

  void accept() {
    for (;;) {
      sockaddr_in addr{};
      socklen_t len = sizeof(addr);
      const int fd = ::accept4(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len,
                               SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      if (clients.size() >= options.max_clients + kExtraSockets) {
        ++refused;
        ::close(fd);
        continue;
      }
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      // A small kernel send buffer: what a slow client has not read stays in our count
      // (pendingBytes), where the caller bounds it, instead of megabytes in the kernel.
      const int send_buffer = static_cast<int>(options.socket_send_buffer);
      if (send_buffer > 0)
        ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &send_buffer, sizeof(send_buffer));
      char ip[INET_ADDRSTRLEN] = {};
      ::inet_ntop(AF_INET, &addr.sin_addr, ip, sizeof(ip));
      auto client = std::make_unique<Client>();
      client->id = next_id++;
      client->fd = fd;
      client->accepted_at = now();
      client->peer = std::string(ip) + ":" + std::to_string(ntohs(addr.sin_port));
      attach(*client);
      clients.emplace(client->id, std::move(client));
    }
  }

  void attach(Client& client) {
    const ClientId id = client.id;
    client.con = server.get_connection();
    Server::connection_ptr& con = client.con;
    con->set_max_message_size(options.max_message_bytes);
    con->set_write_handler(
        [this, id](websocketpp::connection_hdl, const char* data, std::size_t size) {
          if (Client* c = find(id)) c->out.append(data, size);
          return websocketpp::lib::error_code();
        });
    con->set_shutdown_handler([this, id](websocketpp::connection_hdl) {
      if (Client* c = find(id)) c->closing = true;
      return websocketpp::lib::error_code();
    });
    con->set_validate_handler([this, id](websocketpp::connection_hdl) { return validate(id); });
    con->set_open_handler([this, id](websocketpp::connection_hdl) { opened(id); });
    con->set_message_handler([this, id](websocketpp::connection_hdl, Server::message_ptr m) {
      Client* c = find(id);
      if (c == nullptr || !c->open) return;
      if (m->get_opcode() == websocketpp::frame::opcode::text) {
        if (handlers.text) handlers.text(id, m->get_payload());
      } else if (handlers.binary) {
        handlers.binary(id, m->get_payload());
      }
    });
    con->set_close_handler([this, id](websocketpp::connection_hdl) {
      if (Client* c = find(id)) c->closing = true;
    });
    con->set_fail_handler([this, id](websocketpp::connection_hdl) {
      if (Client* c = find(id)) c->closing = true;
    });
    con->start();
  }

  bool validate(ClientId id) {
    Client* c = find(id);
    if (c == nullptr) return false;
    const std::vector<std::string>& offered = c->con->get_requested_subprotocols();
    for (const std::string& ours : options.subprotocols) {
      for (const std::string& theirs : offered) {
        if (theirs == ours) {
          c->con->select_subprotocol(ours);
          return true;
        }
      }
    }
    std::string names;
    for (const std::string& ours : options.subprotocols)
      names += (names.empty() ? "" : ", ") + ours;
    c->con->set_status(websocketpp::http::status_code::bad_request);
    c->con->set_body("tether_bridge: offer one of the WebSocket subprotocols " + names + "\n");
    return false;
  }

  void opened(ClientId id) {
    Client* c = find(id);
    if (c == nullptr) return;
    if (open_count >= options.max_clients) {
      ++refused;
      const std::string text = handlers.refuse ? handlers.refuse(open_count) : "";
      if (!text.empty()) c->con->send(text, websocketpp::frame::opcode::text);
      websocketpp::lib::error_code ec;
      c->con->close(websocketpp::close::status::try_again_later,
                    "too many clients (maximum " + std::to_string(options.max_clients) + ")", ec);
      return;
    }
    c->open = true;
    ++open_count;
    if (handlers.open) handlers.open(id, c->con->get_subprotocol(), c->peer);
  }

  void readFrom(Client& c) {
    char buffer[65536];
    for (int rounds = 0; rounds < 16; ++rounds) {
      const ssize_t n = ::recv(c.fd, buffer, sizeof(buffer), 0);
      if (n == 0) {
        c.dead = true;
        return;
      }
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c.dead = true;
        return;
      }
      std::size_t used = 0;
      while (used < static_cast<std::size_t>(n) && !c.closing) {
        const std::size_t k = c.con->read_some(buffer + used, static_cast<std::size_t>(n) - used);
        if (k == 0) break;
        used += k;
      }
      if (c.closing && c.pending() == 0) return;
    }
  }

  void writeTo(Client& c) {
    while (c.pending() > 0) {
      const ssize_t n = ::send(c.fd, c.out.data() + c.out_at, c.pending(), MSG_NOSIGNAL);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c.dead = true;
        break;
      }
      c.out_at += static_cast<std::size_t>(n);
    }
    if (c.out_at == c.out.size()) {
      c.out.clear();
      c.out_at = 0;
    } else if (c.out_at > (1u << 16) && c.out_at > c.out.size() / 2) {
      c.out.erase(0, c.out_at);
      c.out_at = 0;
    }
  }

  void remove(ClientId id) {
    const auto it = clients.find(id);
    if (it == clients.end()) return;
    std::unique_ptr<Client> c = std::move(it->second);
    clients.erase(it);
    ::close(c->fd);
    if (c->open) {
      --open_count;
      if (handlers.close) handlers.close(id);
    }
  }

  void poll(int timeout_ms) {
    std::vector<pollfd> fds;
    std::vector<ClientId> ids;
    fds.reserve(clients.size() + 1);
    fds.push_back({listen_fd, POLLIN, 0});
    for (const auto& [id, c] : clients) {
      fds.push_back({c->fd, static_cast<short>(POLLIN | (c->pending() > 0 ? POLLOUT : 0)), 0});
      ids.push_back(id);
    }
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR) return;
    if (fds[0].revents & POLLIN) accept();
    const double t = now();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      Client* c = find(ids[k]);
      if (c == nullptr) continue;
      const short ev = fds[k + 1].revents;
      if (ev & (POLLERR | POLLNVAL)) c->dead = true;
      if (!c->dead && (ev & (POLLIN | POLLHUP))) readFrom(*c);
      if (!c->dead && c->pending() > 0) writeTo(*c);
      if (!c->open && !c->closing && t - c->accepted_at > options.handshake_timeout_s) {
        c->dead = true;
      }
    }
    std::vector<ClientId> gone;
    for (const auto& [id, c] : clients) {
      if (c->dead || (c->closing && c->pending() == 0)) gone.push_back(id);
    }
    for (const ClientId id : gone) remove(id);
  }
};

WsServer::WsServer(WsOptions options, WsHandlers handlers) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handlers = std::move(handlers);
  impl_->server.clear_access_channels(websocketpp::log::alevel::all);
  impl_->server.clear_error_channels(websocketpp::log::elevel::all);
  impl_->listen();
}

WsServer::~WsServer() {
  for (auto& [id, c] : impl_->clients) ::close(c->fd);
  if (impl_->listen_fd >= 0) ::close(impl_->listen_fd);
}

void WsServer::poll(int timeout_ms) {
  impl_->poll(timeout_ms);
}

bool WsServer::sendText(ClientId client, const std::string& payload) {
  Impl::Client* c = impl_->find(client);
  if (c == nullptr || !c->open || c->closing || c->dead) return false;
  const websocketpp::lib::error_code ec = c->con->send(payload, websocketpp::frame::opcode::text);
  if (!ec && c->pending() > 0) impl_->writeTo(*c);
  return !ec;
}

bool WsServer::sendBinary(ClientId client, const void* data, std::size_t size) {
  Impl::Client* c = impl_->find(client);
  if (c == nullptr || !c->open || c->closing || c->dead) return false;
  const websocketpp::lib::error_code ec =
      c->con->send(data, size, websocketpp::frame::opcode::binary);
  if (!ec && c->pending() > 0) impl_->writeTo(*c);
  return !ec;
}

void WsServer::close(ClientId client, std::uint16_t code, const std::string& reason) {
  Impl::Client* c = impl_->find(client);
  if (c == nullptr || c->closing || c->dead) return;
  websocketpp::lib::error_code ec;
  c->con->close(code, reason.substr(0, 123), ec);
  if (ec) c->dead = true;
}

std::size_t WsServer::pendingBytes(ClientId client) const {
  const Impl::Client* c = impl_->find(client);
  return c == nullptr ? 0 : c->pending();
}

std::size_t WsServer::openClients() const {
  return impl_->open_count;
}
std::size_t WsServer::sockets() const {
  return impl_->clients.size();
}
int WsServer::port() const {
  return impl_->port;
}
std::uint64_t WsServer::refusedClients() const {
  return impl_->refused;
}

}  // namespace tether::ws
