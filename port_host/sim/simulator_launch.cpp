#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {

// --- launching nodes --------------------------------------------------------

void Simulator::launch(Node& n, hal::ResetCause cause) {
  n.decoder = hal::wire::FrameDecoder();
  n.pending = 0;
  n.wdt_started = false;
  n.requests_since_wait = 0;
  n.bye_code = -1;
  n.shutting_down = false;
  n.uart_rx.clear();
  n.local_us = std::max(n.local_us, now_us_);
  n.horizon_us = n.local_us;
  if (n.power) {  // the board powers up: every load at its power-on state
    advance_power(n, n.local_us);
    n.power->loads().power_on_defaults();
    if (n.uhf) set_radio_load(n, n.local_us);
    if (n.sband) set_sband_load(n, n.local_us);
  }
  if (n.spec.kind == "qemu") {
    launch_qemu(n);
  } else if (opt_.launch == "thread") {
    launch_thread(n);
  } else {
    launch_process(n);
  }
  ::fcntl(n.rfd, F_SETFL, ::fcntl(n.rfd, F_GETFL) | O_NONBLOCK);
  n.state = Node::State::running;
  n.resume = nullptr;  // a sequence of the previous life ends with it
  ++n.sum.boots;
  log(n, "start", std::string("kind=") + n.spec.kind + " reset=" + hal::to_string(cause));
  n.reset_cause = cause;  // told to the node in the handshake
  if (!handshake(n)) {
    finish(n, "handshake_failed");
    return;
  }
  serve(n);
}

void Simulator::launch_process(Node& n) {
  if (opt_.node_exe.empty()) throw std::runtime_error("no node executable for process launch");
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(sv[0]);
    const int fd = ::dup(sv[1]);  // dup clears CLOEXEC for the child's copy
    const std::string fds = std::to_string(fd);
    ::execl(opt_.node_exe.c_str(), opt_.node_exe.c_str(), "--fd", fds.c_str(),
            static_cast<char*>(nullptr));
    std::fprintf(stderr, "swarmsat-sim: cannot run %s: %s\n", opt_.node_exe.c_str(),
                 std::strerror(errno));
    ::_exit(127);
  }
  ::close(sv[1]);
  n.pid = pid;
  n.rfd = n.wfd = sv[0];
}

void Simulator::launch_thread(Node& n) {
  if (!opt_.thread_entry) throw std::runtime_error("no node entry for thread launch");
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
  n.rfd = n.wfd = sv[0];
  NodeThreadEntry entry = opt_.thread_entry;
  Node* raw = &n;
  const int fd = sv[1];
  n.thread = std::thread([entry, raw, fd] {
    raw->thread_rc = entry(fd);
    ::close(fd);
  });
}

void Simulator::launch_qemu(Node& n) {
  const std::string elf = n.spec.elf.empty() ? opt_.qemu_elf : n.spec.elf;
  if (elf.empty()) throw std::runtime_error(n.spec.name + ": kind qemu needs an elf (--qemu-elf)");
  if (!std::filesystem::exists(elf)) throw std::runtime_error(n.spec.name + ": no image " + elf);
  n.fifo_prefix = std::filesystem::absolute(opt_.out_dir).string() + "/" + n.spec.name;
  const std::string g2s = n.fifo_prefix + ".g2s", s2g = n.fifo_prefix + ".s2g";
  for (const std::string& p : {g2s, s2g}) {
    ::unlink(p.c_str());
    if (::mkfifo(p.c_str(), 0600) != 0)
      throw std::runtime_error("mkfifo " + p + ": " + std::strerror(errno));
  }
  n.rfd = ::open(g2s.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (n.rfd < 0) throw std::runtime_error("open " + g2s + ": " + std::strerror(errno));
  const std::string qlog = opt_.out_dir + "/" + n.spec.name + ".qemu.log";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    const int lf = ::open(qlog.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (lf >= 0) {
      ::dup2(lf, 1);
      ::dup2(lf, 2);
    }
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    const std::string append = "sim " + n.fifo_prefix;
    ::execlp(opt_.qemu_bin.c_str(), opt_.qemu_bin.c_str(), "-M", "mps2-an386", "-nographic",
             "-monitor", "none", "-semihosting-config", "enable=on,target=native", "-kernel",
             elf.c_str(), "-append", append.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "cannot run %s: %s\n", opt_.qemu_bin.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  n.pid = pid;
  // The guest opens g2s for writing, then s2g for reading; wait for the latter.
  const double give_up = wall_now() + opt_.unresponsive_s;
  while ((n.wfd = ::open(s2g.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC)) < 0) {
    int status = 0;
    if (errno != ENXIO || ::waitpid(pid, &status, WNOHANG) == pid || wall_now() > give_up) {
      n.pid = -1;
      throw std::runtime_error(n.spec.name + ": QEMU did not open the wire (see " + qlog + ")");
    }
    ::usleep(2000);
  }
  ::fcntl(n.wfd, F_SETFL, ::fcntl(n.wfd, F_GETFL) & ~O_NONBLOCK);
}

void Simulator::stop(Node& n) {
  n.wdt_started = false;  // a board without power has no watchdog running
  if (n.rfd >= 0) ::close(n.rfd);
  if (n.wfd >= 0 && n.wfd != n.rfd) ::close(n.wfd);
  n.rfd = n.wfd = -1;
  if (n.thread.joinable()) {
    n.thread.join();
    n.sum.exit_code = n.thread_rc;
  }
  if (n.pid > 0) {
    int status = 0;
    const double give_up = wall_now() + 10;
    while (::waitpid(n.pid, &status, WNOHANG) == 0) {
      if (wall_now() > give_up) {
        ::kill(n.pid, SIGKILL);
        ::waitpid(n.pid, &status, 0);
        break;
      }
      ::usleep(1000);
    }
    n.sum.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    n.pid = -1;
  }
  if (!n.fifo_prefix.empty()) {
    ::unlink((n.fifo_prefix + ".g2s").c_str());
    ::unlink((n.fifo_prefix + ".s2g").c_str());
    n.fifo_prefix.clear();
  }
}

void Simulator::finish(Node& n, const std::string& why) {
  if (n.state == Node::State::finished) return;
  n.state = Node::State::finished;
  n.console.flush();
  stop(n);
  if (n.sum.exit_code < 0 && n.bye_code >= 0) n.sum.exit_code = n.bye_code;
  log(n, "exit", "why=" + why + " code=" + std::to_string(n.sum.exit_code));
}

void Simulator::restart(Node& n, hal::ResetCause cause, const std::string& why) {
  log(n, "reset", "why=" + why);
  n.state = Node::State::finished;
  n.console.flush();
  stop(n);
  if (n.sum.restarts >= static_cast<uint32_t>(opt_.max_restarts)) {
    log(n, "exit", "why=too_many_restarts");
    return;
  }
  ++n.sum.restarts;
  n.sum.exit_code = -1;
  launch(n, cause);
}

}  // namespace swarmsat::sim
