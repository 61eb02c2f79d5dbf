# One CSV row of the light model's error against run time (light-reference.mk error-vs-time), for the model $m
# with $bounces bounces and $rays sky rays per sample: the time of one source sun's work (the fit and the albedo
# of the five sources, and the six renders of the new views) and the medians over views and suns of the shade
# albedo's MAE and of the relit views' RMSE in shade and where the sources were in shade. Input: jq -s.
def median: sort | .[length / 2 | floor];
map(select(.model == $m)) as $r
| ($r | map(select(.kind == "relight"))) as $l
| ($r | map(select(.kind == "albedo"))) as $a
| [$m, $bounces, $rays,
   (($a | map(.fit_seconds + .albedo_seconds) | add / length) + 6 * ($l | map(.render_seconds) | add / length)),
   ($a | map(select(.shade.pixels >= 200) | .shade.mae) | median),
   ($l | map(select(.shade.pixels >= 200) | .shade.rmse) | median),
   ($l | map(select(.sunlit_was_shade.pixels >= 200) | .sunlit_was_shade.rmse) | median)]
| @csv
