# 64-bit ARM (Jetson, Raspberry Pi 4/5 with a 64-bit OS) with Debian's
# g++-aarch64-linux-gnu. Tests run under qemu-aarch64 (qemu-user).
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(ARIADNE_CROSS_TRIPLE aarch64-linux-gnu)
set(ARIADNE_QEMU_ARCH aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/cross-linux-gnu.cmake)
