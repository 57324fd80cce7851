# tools targets

find_package(CLI11 QUIET)
add_executable(cncfnn-canpeer cncfnn-canpeer.cpp)
target_link_libraries(cncfnn-canpeer PRIVATE cncfnn_can_peer)
if(TARGET CLI11::CLI11)
  target_link_libraries(cncfnn-canpeer PRIVATE CLI11::CLI11)
endif()
cncfnn_set_warnings(cncfnn-canpeer)
