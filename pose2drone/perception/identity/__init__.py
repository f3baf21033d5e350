"""Who the user is: head boxes from joints, dlib face templates, and the tracker that keeps the
registered user among everyone in the frame (UserTracker)."""
