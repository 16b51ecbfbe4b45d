# SPDX-License-Identifier: MIT
# A consumer of the installed CMake package (tests/install/check_install.sh):
#   firmware: the firmware example of docs/estimator.md (EMGSS_FIRMWARE_EXAMPLE, the copy that
#             tests/firmware keeps in sync with the doc) against emgss::emgss_core;
#   hosted:   hosted.c against emgss::emgss_io and emgss::emgss_offline.
cmake_minimum_required(VERSION 3.16)
project(emgss_consumer C)
set(CMAKE_C_STANDARD 11)
find_package(emgss 0.1 REQUIRED)
add_executable(firmware ${EMGSS_FIRMWARE_EXAMPLE})
target_link_libraries(firmware PRIVATE emgss::emgss_core)
target_compile_options(firmware PRIVATE -Wall -Wextra -Werror)
add_executable(hosted hosted.c)
target_link_libraries(hosted PRIVATE emgss::emgss_io emgss::emgss_offline)
target_compile_options(hosted PRIVATE -Wall -Wextra -Werror)
