"""Task definitions: per env a frozen parameter record and the scalar rules of its episode
(start, step, observation, reward, termination), compiled once by :mod:`airship_gym.jit`."""
