# One row of the light family's tables (light-family.mk) for the group $g and model $m. $table "errors": the worst
# relit pair (linear PSNR against the new sun's white level, and as 8-bit sRGB) per class and the worst
# pseudo-albedo MAE; $table "where": which scene, view and suns each worst is. Classes of fewer than 200 pixels
# are left out. Input: all summary lines (jq -s).
def r2: if . == null then "-" else . * 100 | round / 100 end;
def r4: if . == null then "-" else . * 10000 | round / 10000 end;
def scored(class): map({line: ., score: class} | select(.score.pixels >= 200));
def pair: if . == null then "-" else "\(.scene) \(.view) \(.source_sun)" + (if .new_sun then " -> \(.new_sun)" else "" end) end;
def lowest(class; key): scored(class) | min_by(.score[key]);
def highest(class; key): scored(class) | max_by(.score[key]);
map(select(.group == $g and .model == $m)) as $r
| ($r | map(select(.kind == "relight"))) as $l
| ($r | map(select(.kind == "albedo"))) as $a
| if ($r | length) == 0 then empty
  elif $table == "where" then
    "| \($g) | \($m) | \($l | lowest(.sunlit; "psnr_db") | .line | pair) | \($l | lowest(.sunlit_was_shade; "psnr_db") | .line | pair) "
    + "| \($l | lowest(.shade; "psnr_db") | .line | pair) | \($a | highest(.sunlit; "mae") | .line | pair) "
    + "| \($a | highest(.shade; "mae") | .line | pair) |"
  else
    "| \($g) | \($m) | \($l | lowest(.sunlit; "psnr_db") | .score.psnr_db | r2) | \($l | lowest(.sunlit; "psnr_srgb8_db") | .score.psnr_srgb8_db | r2) "
    + "| \($l | lowest(.sunlit_was_shade; "psnr_db") | .score.psnr_db | r2) | \($l | lowest(.shade; "psnr_db") | .score.psnr_db | r2) "
    + "| \($a | highest(.sunlit; "mae") | .score.mae | r4) | \($a | highest(.shade; "mae") | .score.mae | r4) |"
  end
