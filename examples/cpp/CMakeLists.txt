# A program of your own on the installed headstart package:
#   cmake --install build --prefix $HOME/opt/headstart
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=$HOME/opt/headstart
#   cmake --build build-example && ./build-example/watch_solve
cmake_minimum_required(VERSION 3.20)
project(headstart_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(headstart REQUIRED)
add_executable(watch_solve watch_solve.cpp)
target_link_libraries(watch_solve PRIVATE headstart::headstart)
