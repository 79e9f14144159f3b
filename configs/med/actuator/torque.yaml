# Direct free-moment source on the swing leg, the thesis's actuator model: 0 <= u <= 5 N·m,
# no delay, no actuator state (Kreuk 2021, §IV-A).
kind: torque
torque_min_nm: 0.0
torque_max_nm: 5.0
