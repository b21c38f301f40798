# The only target whose sources include rtklib.h; rtklib_debian carries Debian's exact
# compile definitions, PRIVATE so they never leak into code that does not include the header.
livgo_add_library(livgo_rtklib
  SOURCES rtklib_adapter.cpp atmosphere.cpp broadcast_orbit.cpp navigation.cpp rinex_writer.cpp
          satellite_states.cpp ubx_decoder.cpp
  DEPS livgo_core)
target_link_libraries(livgo_rtklib PRIVATE rtklib_debian)
# libRTKLib.so calls back into showmsg/settspan/settime, defined in rtklib_adapter.cpp. A shared
# library's undefined symbols do not make the linker go back into static archives, so mark
# them undefined up front: every program linking the adapter then pulls that object in.
target_link_options(livgo_rtklib INTERFACE
  "LINKER:--undefined=showmsg" "LINKER:--undefined=settspan" "LINKER:--undefined=settime")
