# 32-bit ARM, hard float (Debian armhf: ARMv7-A, VFPv3-D16; Raspberry Pi OS
# 32-bit) with Debian's g++-arm-linux-gnueabihf. Tests run under qemu-arm.
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(ARIADNE_CROSS_TRIPLE arm-linux-gnueabihf)
set(ARIADNE_QEMU_ARCH arm)
include(${CMAKE_CURRENT_LIST_DIR}/cross-linux-gnu.cmake)
