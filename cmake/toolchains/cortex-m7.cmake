# Bare-metal Cortex-M7 with double-precision FPU (e.g. STM32H7). Only lib/ is built: it proves that
# the library needs no operating system, no heap and no exceptions.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(OGPOE_MCU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${OGPOE_MCU_FLAGS} -ffunction-sections -fdata-sections")
# newlib declares no alloca under strict -std=c++17, so Eigen would leave EIGEN_ALLOCA undefined
# and give its small level-2 product temporaries to aligned_malloc; the builtin keeps them on the
# stack (what every hosted target does), and the no-heap check then passes on this target too.
set(CMAKE_CXX_FLAGS_INIT
    "${OGPOE_MCU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -DEIGEN_ALLOCA=__builtin_alloca")
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(OGPOE_LIB_ONLY ON CACHE BOOL "" FORCE)
