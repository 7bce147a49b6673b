# The evaluation report's pure parts: statistics and the SVG plot (no Vulkan, no files).
sppnet_gtest(test_report test_pose_metrics.cpp test_svg_plot.cpp LIBS sppnet_report)

# The contribution map's drawing (OpenCV, no Vulkan, no files).
sppnet_gtest(test_contribution_plot test_contribution_plot.cpp LIBS sppnet_report)

# The geometric baseline: descriptor matching and PnP on a synthetic map with known poses (OpenCV, no Vulkan).
sppnet_gtest(test_pnp_baseline test_pnp_baseline.cpp LIBS sppnet_evaluation)

# Leftovers of killed runs: which names are whose, and that only those of gone processes are removed.
sppnet_gtest(test_stale_files test_stale_files.cpp LIBS sppnet_workspace)

# The training log's loss curve (read back from the CSV, drawn as SVG; no Vulkan).
sppnet_gtest(test_loss_curve test_loss_curve.cpp LIBS sppnet_report)

# The realism report (synthetic views at the test poses against the real images), on views built by hand.
sppnet_gtest(test_realism_report test_realism_report.cpp LIBS sppnet_evaluation)
