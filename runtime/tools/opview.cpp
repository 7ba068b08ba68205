// ogpoe_opview: the operator view. Talks to a running runtime over its operator socket
// (operator_socket in the configuration).
//
//   ogpoe_opview [--socket PATH] status            state, fault reason, counters, K, model age
//   ogpoe_opview [--socket PATH] watch [PERIOD_S]  status, refreshed until Ctrl-C
//   ogpoe_opview [--socket PATH] hist STAGE        one stage's histogram (e.g. wake_latency)
//   ogpoe_opview [--socket PATH] stop              request an orderly safe stop
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ogpoe/runtime/operator_link.hpp"

namespace {
void usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--socket PATH] status | watch [PERIOD_S] | hist STAGE | stop\n"
               "  PATH defaults to $OGPOE_OPERATOR_SOCKET, then /tmp/ogpoe-operator.sock\n"
               "  STAGE: wake_latency read step safety write cycle\n",
               argv0);
}
}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("OGPOE_OPERATOR_SOCKET");
  std::string path = env != nullptr ? env : "/tmp/ogpoe-operator.sock";
  int i = 1;
  if (i + 1 < argc && std::strcmp(argv[i], "--socket") == 0) {
    path = argv[i + 1];
    i += 2;
  }
  if (i >= argc) {
    usage(argv[0]);
    return 2;
  }
  const std::string cmd = argv[i];
  std::string request;
  double watch_s = 0.0;
  if (cmd == "status" || cmd == "stop") {
    request = cmd;
  } else if (cmd == "hist" && i + 1 < argc) {
    request = "hist " + std::string(argv[i + 1]);
  } else if (cmd == "watch") {
    request = "status";
    watch_s = i + 1 < argc ? std::atof(argv[i + 1]) : 1.0;
    if (!(watch_s > 0.0)) watch_s = 1.0;
  } else {
    usage(argv[0]);
    return 2;
  }
  for (;;) {
    std::string reply;
    std::string error;
    if (!ogpoe::runtime::operator_request(path, request, reply, error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    if (watch_s > 0.0) std::printf("\033[H\033[2J");
    std::fputs(reply.c_str(), stdout);
    std::fflush(stdout);
    if (reply.rfind("error:", 0) == 0) return 1;
    if (watch_s <= 0.0) return 0;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(watch_s);
    ts.tv_nsec = static_cast<long>((watch_s - static_cast<double>(ts.tv_sec)) * 1e9);
    nanosleep(&ts, nullptr);
  }
}
