# One line of a dataset's index from a render's report; $item is VIEW/SUN/SENSOR.
($item | split("/")) as $k
| {view: $k[0], sun: $k[1], sensor: $k[2], outputs, rays, shadow_rays, render_seconds}
