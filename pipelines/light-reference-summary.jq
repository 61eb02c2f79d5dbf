# One row of the light reference's tables (light-reference.mk) for the model $m. $table "errors": the worst relit
# view and sun pair (sunlit pixels; those that were in shade in the sources; shade) and the worst pseudo-albedo
# MAE (sunlit, shade), classes of fewer than 200 pixels left out. $table "cost": the mean time of one fit, one
# albedo of the five sources and one render. $table "parts": the worst relit pair of the error split (light only,
# albedo only; eval/light_score.hpp). Input: all summary lines (jq -s).
def r2: . * 100 | round / 100;
def r4: . * 10000 | round / 10000;
def scored(class): map(class | select(.pixels >= 200));
map(select(.model == $m)) as $r
| ($r | map(select(.kind == "relight"))) as $l
| ($r | map(select(.kind == "albedo"))) as $a
| if $table == "cost" then
    "| \($m) | \($a | map(.fit_seconds) | add / length | r2) | \($a | map(.albedo_seconds) | add / length | r2) "
    + "| \($l | map(.render_seconds) | add / length | r2) |"
  elif $table == "parts" then
    "| \($m) | \($l | scored(.light_only.sunlit) | map(.psnr_db) | min | r2) | \($l | scored(.light_only.sunlit_was_shade) | map(.psnr_db) | min | r2) "
    + "| \($l | scored(.light_only.shade) | map(.psnr_db) | min | r2) | \($l | scored(.albedo_only.sunlit) | map(.psnr_db) | min | r2) "
    + "| \($l | scored(.albedo_only.sunlit_was_shade) | map(.psnr_db) | min | r2) | \($l | scored(.albedo_only.shade) | map(.psnr_db) | min | r2) |"
  else
    "| \($m) | \($l | scored(.sunlit) | map(.psnr_db) | min | r2) | \($l | scored(.sunlit_was_shade) | map(.psnr_db) | min | r2) "
    + "| \($l | scored(.shade) | map(.psnr_db) | min | r2) | \($a | scored(.sunlit) | map(.mae) | max | r4) "
    + "| \($a | scored(.shade) | map(.mae) | max | r4) |"
  end
