# tools targets
add_executable(cncfnn-leeteng cncfnn-leeteng.cpp)
target_link_libraries(cncfnn-leeteng PRIVATE cncfnn_core)
cncfnn_set_warnings(cncfnn-leeteng)
