# One row of the study's table from a pair's summary (pipelines/stereo.mk): $p the parameter, $v its value.
[$p, $v,
 .["disparity-score"].visible.mean_error_px, .["disparity-score"].visible.bad["2"], .["disparity-score"].visible.density,
 .["dsm-score"].all.mae_m, .["dsm-score"].all.rmse_m, .["dsm-score"].all.nmad_m, .["dsm-score"].all.completeness["1m"],
 ([.["dsm-score"].objects[] | select(.object == 1) | .mae_m] | first // null)]
| @tsv
