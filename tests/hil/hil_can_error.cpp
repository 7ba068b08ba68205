// Injects one controller error frame on a SocketCAN interface, as a CAN driver reports the
// controller's state (vcan delivers it to every socket subscribed to error frames):
//   ogpoe_hil_can_error vcan0 passive   error-passive, TEC 136 / REC 5
//   ogpoe_hil_can_error vcan0 busoff    bus-off
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  if (argc != 3 || (std::strcmp(argv[2], "passive") != 0 && std::strcmp(argv[2], "busoff") != 0)) {
    std::printf("usage: ogpoe_hil_can_error IFACE passive|busoff\n");
    return 2;
  }
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, argv[1], IFNAMSIZ - 1);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  if (fd < 0 || ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    std::printf("hil_can_error: no interface %s\n", argv[1]);
    return 2;
  }
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) return 2;
  can_frame f{};
  f.can_dlc = CAN_ERR_DLC;
  if (std::strcmp(argv[2], "passive") == 0) {
    f.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT;
    f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
    f.data[6] = 136;
    f.data[7] = 5;
  } else {
    f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  }
  const bool ok = write(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  std::printf("hil_can_error: %s frame on %s %s\n", argv[2], argv[1], ok ? "sent" : "NOT sent");
  close(fd);
  return ok ? 0 : 1;
}
