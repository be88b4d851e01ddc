# A host engine's build, in miniature: it knows nothing of Impasto's sources or of OpenCV and the rest,
# only the installed package. Driven by tests/install_consume_test.sh (ctest InstallAndConsume).
cmake_minimum_required(VERSION 3.20)
project(impasto_consumer LANGUAGES CXX)

find_package(impasto REQUIRED)

add_executable(impasto_consumer main.cpp)
target_link_libraries(impasto_consumer PRIVATE impasto::impasto)
target_compile_options(impasto_consumer PRIVATE -Wall -Wextra -Werror)
