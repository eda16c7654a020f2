# Build the embedding example against an installed eqtune:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-embed
cmake_minimum_required(VERSION 3.25)
project(eqtune_embed LANGUAGES C)
set(CMAKE_C_STANDARD 11)
find_package(eqtune 0.1 REQUIRED)
add_executable(embed embed.c)
target_link_libraries(embed PRIVATE eqtune::eqtune)
