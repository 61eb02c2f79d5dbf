# One line of a dataset's index from a render's report; $item is VIEW/SUN/SENSOR. The render wrote into
# VIEW/SUN/SENSOR.partial, renamed when it was whole: its paths are given as they are after the rename.
($item | split("/")) as $k
| {view: $k[0], sun: $k[1], sensor: $k[2],
   outputs: (.outputs | walk(if type == "string" then sub("\\.partial/"; "/") else . end)), rays, shadow_rays,
   render_seconds}
