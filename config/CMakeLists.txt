# cncfnn_model_store: model file persistence (atomic save, checked load).
add_library(cncfnn_model_store STATIC model_store.cpp)
target_link_libraries(cncfnn_model_store PUBLIC cncfnn_core)
cncfnn_set_warnings(cncfnn_model_store)
