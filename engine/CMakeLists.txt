# Each sub-folder is one library; the data flows one way: util -> core (+ contact, body) -> scene ->
# record. analysis depends only on util (it reads files), so external data goes through the
# same code. Order matters: a library is added after those it links.
foreach(sub util batch analysis contact body core scene record gap)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
