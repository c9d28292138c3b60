"""Vehicles (moving force, sprung mass, 4-DOF car, 10-DOF coach) as planar multibody layouts, trains of
them, the thesis's and real trains by name, train files, the description of vehicles users bring (Exudyn
plug-ins), and a train's prescribed motion with the kinematics of its wheels on the deck.
"""
