# A fitted sensor (umbra-fit-sensor's views line) given the errors of seed §4.1: roll jitter of about 1.7 px at
# 100 Hz (6 periods over the image) and a yaw drift on the platform; the detector line split into two arrays butted with a step of 2 px
# across the line (the first 400 detectors, then the rest), and random detector offsets.
.name = "img2-physical-errors"
| .camera.platform.errors = {"seed": 4,
    "roll": {"sinusoids": [{"amplitude_urad": 1.2, "frequency_hz": 100}]},
    "yaw": {"random_walk_urad_per_sqrt_s": 300}}
| .camera.sensor.detector_offsets = {"sigma_along_line_um": 1, "sigma_across_line_um": 2, "seed": 4}
| .camera.sensor.arrays[0] as $a
| ($a.pitch_um / 1000) as $p
| ($a.centre_mm[0] - $a.detectors * $p / 2) as $start
| .camera.sensor.arrays = [
    ($a | .detectors = 400 | .centre_mm = [$start + 200 * $p, $a.centre_mm[1]]),
    ($a | .detectors = ($a.detectors - 400) | .first_column = 400
        | .centre_mm = [$start + 400 * $p + ($a.detectors - 400) * $p / 2, $a.centre_mm[1] + 2 * $p])]
