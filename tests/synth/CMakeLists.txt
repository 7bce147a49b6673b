sppnet_gtest(test_synth_conventions test_conventions.cpp LIBS sppnet_synth)
sppnet_gtest(test_synth_nvm test_nvm.cpp LIBS sppnet_synth)
sppnet_gtest(test_synth_cambridge test_cambridge.cpp LIBS sppnet_synth)
sppnet_gtest(test_synth_colmap test_colmap.cpp colmap_writer.cpp LIBS sppnet_synth)
