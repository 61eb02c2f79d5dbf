# The flight of samples/sensors/flight-over-giza-jitter.json at altitude $h and speed $v with its jitter scaled to
# $j microradians of roll (pitch 3/4 of it, the yaw walk $j/2 per root second); $j = 0: no errors at all.
.start[2] = $h | .speed_m_s = $v
| if $j == 0 then del(.errors)
  else .errors.roll.sinusoids[0].amplitude_urad = $j
     | .errors.pitch.sinusoids[0].amplitude_urad = 0.75 * $j
     | .errors.yaw.random_walk_urad_per_sqrt_s = 0.5 * $j
  end
