# One thin main per executable; the work is in lib/.
function(umbra_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

umbra_tool(umbra-import-colmap import_colmap.cpp umbra_io)
umbra_tool(umbra-import-mesh import_mesh.cpp umbra_mesh)
umbra_tool(umbra-itembuf itembuf.cpp umbra_register)
umbra_tool(umbra-align align.cpp umbra_register)
umbra_tool(umbra-import-rpc import_rpc.cpp umbra_geo umbra_io)
umbra_tool(umbra-make-pyramid make_pyramid.cpp umbra_geo umbra_mesh)
umbra_tool(umbra-register register.cpp umbra_register)
umbra_tool(umbra-ortho ortho.cpp umbra_ortho)
