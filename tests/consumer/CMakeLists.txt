# A project of its own that uses the installed mdem library as any other would:
# find_package(mdem) and the target mdem::mdem (tests/consumer/run.sh builds and runs it).
cmake_minimum_required(VERSION 3.20)
project(mdem_consumer LANGUAGES CXX)
find_package(mdem 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mdem::mdem)
